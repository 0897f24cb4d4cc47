// Expressions as accumulated actions (DESIGN.md step 5; Cai & Yu 2010 eq. 3).
//
// An action unit a stores, per pattern class, relative control-point displacements
// D_a = (dx / W, dy / H). An expression with intensities alpha_a and global intensity g
// moves the class's control points by dP = g * sum_a alpha_a * D_a (*) (W, H).
#pragma once

#include <cstddef>
#include <vector>

#include "bound.hpp"

namespace lianpu {

// dP[f] = gain * sum_a alpha[f * aus + a] * D[a] (*) box_size, for f < frames.
// D holds aus * count vectors (count = control points per lattice); dP frames * count.
void accumulate(const Vec2* D, std::size_t aus, std::size_t count, const double* alpha,
                std::size_t frames, Vec2 box_size, double gain, Vec2* dP);

// All pattern classes of a makeup, bound, with their actions over one shared list of AUs:
// intensities go in, every deformed point of every class comes out, in one call.
//
// A point's displacement is linear in its lattice's control displacements, so under
// intensities alpha it is gain * sum_a alpha_a u_a, u_a being its displacement under
// action a alone. add() evaluates the lattice once per action that moves the class and
// keeps those u_a (16 bytes per point and action); evaluate() only sums them, which costs
// two products per point and active action whatever the lattice's degree. The result
// equals accumulate() then BoundPoints::apply() within rounding (the sums run in another
// order), and a class no action moves gives its points back bit for bit.
//
// Built, then frozen: add() every class, then freeze(); add() on a frozen Rig throws
// InputError. The const members may run in any number of threads at once; add() and
// freeze() must not run while anything else does. (The Python binding freezes the Rig at
// its first evaluate, while it holds the GIL, so no add() can overlap an evaluate.)
class Rig {
  public:
    explicit Rig(std::size_t aus) : aus_(aus) {}

    // Adds a class; D holds aus * lattice.count() relative displacements (zero for AUs
    // that do not act on it). Returns the index of its first point in evaluate()'s output.
    // Throws InputError naming D when D is not finite or a displacement overflows.
    std::size_t add(BoundPoints bound, std::vector<Vec2> D);
    // No add() from now on.
    void freeze() { frozen_ = true; }
    bool frozen() const { return frozen_; }

    std::size_t aus() const { return aus_; }
    std::size_t size() const { return size_; }
    std::size_t classes() const { return parts_.size(); }
    // Index of class k's first point in evaluate()'s output (what add() returned).
    std::size_t offset(std::size_t k) const { return parts_.at(k).offset; }

    // out[f * size() + p] for alpha of frames * aus() intensities.
    void evaluate(const double* alpha, std::size_t frames, double gain, Vec2* out) const;

  private:
    struct Part {
        std::vector<Vec2> points;
        std::vector<std::size_t> acting;  // the actions that move the class, in order
        std::vector<Vec2> u;              // u[k * points.size() + p]: point p under acting[k]
        std::size_t offset;
    };
    std::size_t aus_;
    bool frozen_ = false;
    std::size_t size_ = 0;
    std::vector<Part> parts_;
};

}  // namespace lianpu
