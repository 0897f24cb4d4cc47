// The Jacobian of a lattice's extended map, shared by Lattice's Newton solves and inverse_map.
#pragma once

#include <glm/mat2x2.hpp>

#include "lianpu/lattice.hpp"

namespace lianpu::detail {

// The Jacobian of x -> x + d(s(x), t(x)) on the box b, from the field sample f at x (columns:
// the derivatives along x and along y).
inline glm::dmat2 jacobian(const FieldSample& f, const Box& b) {
    return glm::dmat2(Vec2(1.0 + f.d_s.x / b.width(), f.d_s.y / b.width()),
                      Vec2(f.d_t.x / b.height(), 1.0 + f.d_t.y / b.height()));
}

}  // namespace lianpu::detail
