#include "lianpu/nearest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"

namespace lianpu {

namespace {

// Squared distance from p to the segment from a along ab, inv = 1 / |ab|^2 (0 for a point):
// the projection clamped to the segment. The reciprocal is kept per piece, a division less
// per evaluation (16 % of a query).
inline double segment_distance2(Vec2 p, Vec2 a, Vec2 ab, double inv) {
    const Vec2 ap = p - a;
    const double t = std::min(1.0, std::max(0.0, (ap.x * ab.x + ap.y * ab.y) * inv));
    const Vec2 d = ap - t * ab;
    return d.x * d.x + d.y * d.y;
}

}  // namespace

SegmentGrid::SegmentGrid(const Vec2* starts, const Vec2* ends, std::size_t m) : segments_(m) {
    if (m == 0) fail("starts", "expected at least one segment, got none");
    if (!all_finite(&starts[0].x, 2 * m)) fail("starts", "expected finite coordinates");
    if (!all_finite(&ends[0].x, 2 * m)) fail("ends", "expected finite coordinates");
    Vec2 lo = starts[0], hi = starts[0];
    double total = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
        lo = glm::min(lo, glm::min(starts[j], ends[j]));
        hi = glm::max(hi, glm::max(starts[j], ends[j]));
        total += glm::length(ends[j] - starts[j]);
    }
    const Vec2 extent = hi - lo;
    // A span beyond the doubles (coordinates near +-1e308 on both sides) has no grid.
    if (!std::isfinite(extent.x) || !std::isfinite(extent.y) || !std::isfinite(total))
        fail("starts", "expected segments spanning a finite extent, got coordinates from (" +
                           repr(lo.x) + ", " + repr(lo.y) + ") to (" + repr(hi.x) + ", " +
                           repr(hi.y) + ")");
    const double md = static_cast<double>(m);
    h_ = std::max(
        {std::sqrt(extent.x * extent.y / md), total / md, std::max(extent.x, extent.y) / md});
    if (!(h_ > 0.0)) h_ = 1.0;  // every segment one and the same point
    origin_ = lo;
    // The cell counts, at least one; the ratios are at most about sqrt(m) and m.
    nx_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent.x / h_)));
    ny_ = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(extent.y / h_)));
    // Cut each segment into ceil(length / h) equal pieces, filed by their midpoints.
    std::vector<std::int64_t> cell;
    std::vector<Vec2> a, b;
    a.reserve(2 * m + 1);
    b.reserve(2 * m + 1);
    half_ = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
        const Vec2 s = starts[j], d = ends[j] - starts[j];
        const double len = glm::length(d);
        const auto k = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(len / h_)));
        for (std::int64_t q = 0; q < k; ++q) {
            const Vec2 pa = s + (static_cast<double>(q) / static_cast<double>(k)) * d;
            const Vec2 pb = q + 1 == k
                                ? ends[j]
                                : s + (static_cast<double>(q + 1) / static_cast<double>(k)) * d;
            const Vec2 mid = 0.5 * (pa + pb);
            const auto cx = std::clamp<std::int64_t>(
                static_cast<std::int64_t>(std::floor((mid.x - lo.x) / h_)), 0, nx_ - 1);
            const auto cy = std::clamp<std::int64_t>(
                static_cast<std::int64_t>(std::floor((mid.y - lo.y) / h_)), 0, ny_ - 1);
            cell.push_back(cy * nx_ + cx);
            a.push_back(pa);
            b.push_back(pb);
            // Every point of the piece is within this of its midpoint.
            half_ = std::max({half_, glm::length(pa - mid), glm::length(pb - mid)});
        }
    }
    // Counting sort by cell.
    cell_start_.assign(static_cast<std::size_t>(nx_ * ny_) + 1, 0);
    for (const std::int64_t c : cell) ++cell_start_[static_cast<std::size_t>(c) + 1];
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    std::vector<std::int64_t> next(cell_start_.begin(), cell_start_.end() - 1);
    a_.resize(a.size());
    ab_.resize(a.size());
    inv_.resize(a.size());
    for (std::size_t k = 0; k < cell.size(); ++k) {
        const auto slot = static_cast<std::size_t>(next[static_cast<std::size_t>(cell[k])]++);
        a_[slot] = a[k];
        ab_[slot] = b[k] - a[k];
        const double den = glm::dot(ab_[slot], ab_[slot]);
        inv_[slot] = den > 0.0 ? 1.0 / den : 0.0;
    }
}

double SegmentGrid::nearest(Vec2 p) const {
    const double fx = std::floor((p.x - origin_.x) / h_), fy = std::floor((p.y - origin_.y) / h_);
    // Clamped in double first: a point far outside would overflow the integer conversion.
    const auto cx = static_cast<std::int64_t>(std::clamp(fx, 0.0, static_cast<double>(nx_ - 1)));
    const auto cy = static_cast<std::int64_t>(std::clamp(fy, 0.0, static_cast<double>(ny_ - 1)));
    double best2 = std::numeric_limits<double>::infinity();
    const auto visit = [&](std::int64_t x, std::int64_t y) {
        const auto c = static_cast<std::size_t>(y * nx_ + x);
        for (auto k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
            const auto q = static_cast<std::size_t>(k);
            best2 = std::min(best2, segment_distance2(p, a_[q], ab_[q], inv_[q]));
        }
    };
    const std::int64_t reach = std::max(nx_, ny_);
    for (std::int64_t r = 0; r <= reach; ++r) {
        const std::int64_t x0 = cx - r, x1 = cx + r, y0 = cy - r, y1 = cy + r;
        // The ring of cells at Chebyshev distance r, clipped to the grid.
        for (std::int64_t x = std::max<std::int64_t>(x0, 0); x <= std::min(x1, nx_ - 1); ++x) {
            if (y0 >= 0) visit(x, y0);
            if (r > 0 && y1 < ny_) visit(x, y1);
        }
        for (std::int64_t y = std::max<std::int64_t>(y0 + 1, 0); y <= std::min(y1 - 1, ny_ - 1);
             ++y) {
            if (x0 >= 0) visit(x0, y);
            if (r > 0 && x1 < nx_) visit(x1, y);
        }
        // Unvisited midpoints lie in cells beyond a side of the block that is not the grid's
        // border: at least `lower` from p.
        double lower = std::numeric_limits<double>::infinity();
        if (x0 > 0) lower = std::min(lower, p.x - (origin_.x + static_cast<double>(x0) * h_));
        if (x1 < nx_ - 1)
            lower = std::min(lower, origin_.x + static_cast<double>(x1 + 1) * h_ - p.x);
        if (y0 > 0) lower = std::min(lower, p.y - (origin_.y + static_cast<double>(y0) * h_));
        if (y1 < ny_ - 1)
            lower = std::min(lower, origin_.y + static_cast<double>(y1 + 1) * h_ - p.y);
        if (lower == std::numeric_limits<double>::infinity()) break;  // every cell visited
        const double bound = lower - half_;
        if (bound > 0.0 && best2 <= bound * bound) break;
    }
    return std::sqrt(best2);
}

void SegmentGrid::distances(const Vec2* points, std::size_t n, double* out) const {
    if (n > 0 && !all_finite(&points[0].x, 2 * n)) fail("points", "expected finite coordinates");
    for (std::size_t i = 0; i < n; ++i) out[i] = nearest(points[i]);
}

}  // namespace lianpu
