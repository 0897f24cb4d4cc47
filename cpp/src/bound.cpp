#include "lianpu/bound.hpp"

#include <algorithm>

#include "ffd_block.hpp"

namespace lianpu {

BoundPoints::BoundPoints(Lattice lattice, const Vec2* points, std::size_t n)
    : lattice_(std::move(lattice)), points_(points, points + n) {
    check_points(points, n, "points");
}

void BoundPoints::apply(const Vec2* dP, std::size_t frames, Vec2* out, std::size_t stride) const {
    check_displacements(lattice_, dP, frames, "dP");
    const auto dPw = lattice_.weighted(dP, frames);
    detail::deform_points(lattice_, points_.data(), points_.size(), dPw.data(), frames, out,
                          stride == 0 ? points_.size() : stride);
}

}  // namespace lianpu
