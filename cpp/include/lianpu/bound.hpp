// Points bound to a lattice: the basis is evaluated once, so that every later deformation
// (an expression, an animation frame) costs a small product per point.
#pragma once

#include <cstddef>
#include <vector>

#include "lattice.hpp"

namespace lianpu {

class BoundPoints {
  public:
    BoundPoints(Lattice lattice, const Vec2* points, std::size_t n);

    const Lattice& lattice() const { return lattice_; }
    const std::vector<Vec2>& points() const { return points_; }
    std::size_t size() const { return points_.size(); }

    // out[f * stride + p]: the points under displacements dP[f * count() ...], f < frames;
    // stride 0 means size(). Equal to Lattice::deform on the same points up to rounding
    // (the same operations, but the compiler may fuse them differently).
    void apply(const Vec2* dP, std::size_t frames, Vec2* out, std::size_t stride = 0) const;

  private:
    Lattice lattice_;
    std::vector<Vec2> points_;
    // Per chunk of four points: (l+1) rows of B_i^l(s) * inside / den, then (m+1) rows of
    // B_j^m(t), each four wide (see cpp/src/ffd_block.hpp).
    std::vector<double> basis_;
};

}  // namespace lianpu
