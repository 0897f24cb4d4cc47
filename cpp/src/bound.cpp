#include "lianpu/bound.hpp"

#include <algorithm>

#include "ffd_block.hpp"

namespace lianpu {

using detail::kBlock;

BoundPoints::BoundPoints(Lattice lattice, const Vec2* points, std::size_t n)
    : lattice_(std::move(lattice)), points_(points, points + n) {
    const int rows = lattice_.l() + lattice_.m() + 2;
    const std::size_t blocks = (n + kBlock - 1) / kBlock;
    basis_.assign(blocks * rows * kBlock, 0.0);
    bool all_finite = true;
    for (std::size_t b = 0; b < blocks; ++b) {
        const std::size_t start = b * kBlock;
        const int c = static_cast<int>(std::min<std::size_t>(kBlock, n - start));
        double* bs = basis_.data() + b * rows * kBlock;
        double* bt = bs + (lattice_.l() + 1) * kBlock;
        all_finite &= detail::block_basis(lattice_, points_.data() + start, c, bs, bt);
    }
    if (!all_finite) check_points(points, n, "points");
}

void BoundPoints::apply(const Vec2* dP, std::size_t frames, Vec2* out,
                                  std::size_t stride) const {
    check_displacements(lattice_, dP, frames, "dP");
    const int l = lattice_.l(), m = lattice_.m(), k = lattice_.count();
    std::vector<Vec2> dPw;
    dPw.reserve(frames * k);
    for (std::size_t f = 0; f < frames; ++f) {
        const auto w = lattice_.weighted(dP + f * k);
        dPw.insert(dPw.end(), w.begin(), w.end());
    }
    const std::size_t n = points_.size();
    if (stride == 0) stride = n;
    const int rows = l + m + 2;
    for (std::size_t start = 0, b = 0; start < n; start += kBlock, ++b) {
        const int c = static_cast<int>(std::min<std::size_t>(kBlock, n - start));
        const double* bs = basis_.data() + b * rows * kBlock;
        const double* bt = bs + (l + 1) * kBlock;
        for (std::size_t f = 0; f < frames; ++f)
            detail::block_apply(l, m, bs, bt, points_.data() + start, c, dPw.data() + f * k,
                                out + f * stride + start);
    }
}

}  // namespace lianpu
