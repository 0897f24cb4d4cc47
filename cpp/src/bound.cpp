#include "lianpu/bound.hpp"

#include <algorithm>

#include "ffd_block.hpp"

namespace lianpu {

BoundPoints::BoundPoints(Lattice lattice, const Vec2* points, std::size_t n)
    : lattice_(std::move(lattice)), points_(points, points + n) {
    check_points(points, n, "points");
}

namespace {

void deform_bound(const Lattice& lattice, const std::vector<Vec2>& points, const Vec2* dP,
                  std::size_t frames, Vec2* out, std::size_t stride, bool displacement) {
    check_displacements(lattice, dP, frames, "dP");
    const auto dPw = lattice.weighted(dP, frames);
    detail::deform_points(lattice, points.data(), points.size(), dPw.data(), frames, out,
                          stride == 0 ? points.size() : stride, displacement);
}

}  // namespace

void BoundPoints::apply(const Vec2* dP, std::size_t frames, Vec2* out, std::size_t stride) const {
    deform_bound(lattice_, points_, dP, frames, out, stride, false);
}

void BoundPoints::displacements(const Vec2* dP, std::size_t frames, Vec2* out,
                                std::size_t stride) const {
    deform_bound(lattice_, points_, dP, frames, out, stride, true);
}

}  // namespace lianpu
