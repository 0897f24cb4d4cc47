// Points bound to a lattice: checked and copied once, then deformed again and again (an
// expression, an animation frame), many frames per call.
//
// What the binding keeps is the points themselves. Storing each point's Bernstein basis
// ((l+1) + (m+1) doubles) and streaming it back was measured slower than evaluating it
// again from the point (16 bytes) with the fixed-degree kernels: the product is cheap and
// memory is not (benchmarks/, "apply" against "deform"). With several frames the basis of
// each chunk of points is evaluated once and applied to every frame.
#pragma once

#include <cstddef>
#include <vector>

#include "lattice.hpp"

namespace lianpu {

// Immutable after construction, as Lattice: threads may share BoundPoints.
class BoundPoints {
  public:
    BoundPoints(Lattice lattice, const Vec2* points, std::size_t n);

    const Lattice& lattice() const { return lattice_; }
    const std::vector<Vec2>& points() const { return points_; }
    std::size_t size() const { return points_.size(); }

    // out[f * stride + p]: the points under displacements dP[f * count() ...], f < frames;
    // stride 0 means size(). Identical to Lattice::deform on the same points.
    void apply(const Vec2* dP, std::size_t frames, Vec2* out, std::size_t stride = 0) const;
    // As apply(), but out gets how far each point moves (zero outside the box), not where.
    void displacements(const Vec2* dP, std::size_t frames, Vec2* out, std::size_t stride = 0) const;

  private:
    Lattice lattice_;
    std::vector<Vec2> points_;
};

}  // namespace lianpu
