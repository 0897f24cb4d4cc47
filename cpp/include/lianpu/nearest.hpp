// Exact distance from points to the nearest of a set of segments, through a uniform grid.
//
// The outline metrics of the comparison (python/lianpu/comparison/metrics.py) measure every
// point of one level line against the other level line itself, and the vector deviations
// (deviation.py) every point of one polyline against the other: millions of
// point-to-segment distances per sweep case, where a k-d tree of resampled points was most
// of a case's time and only approximated the distance (to the nearest sample, up to half a
// sample spacing off).
//
// Method. The segments are cut into pieces no longer than the cell size `h`, and each piece
// is filed in the cell of its midpoint (so every piece lies within `half` of its cell, half
// the longest piece). A query visits the cells around its own in growing square rings and
// keeps the smallest exact distance found; a piece not yet visited has its midpoint outside
// the visited block, so it is at least (the distance from the point to the grid's cells
// outside the block) - half away, and the search stops as soon as the best distance is no
// more than that. The result is the exact minimum (the pieces cover the segments, and a
// piece is a segment's sub-segment), up to the rounding of one point-to-segment distance.
//
// Size. With h = max(sqrt(area / m), total length / m, extent / m), the grid has at most
// about m cells and the pieces number at most 2m + 1, for any input; level lines (short
// segments, dense along curves) visit a few dozen pieces per query.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "vec2.hpp"

namespace lianpu {

// Immutable after construction: threads may query one SegmentGrid at once.
class SegmentGrid {
  public:
    // m >= 1 segments [starts[j], ends[j]], finite coordinates whose extent is finite too
    // (InputError otherwise, naming "starts" or "ends"). A segment may have zero length.
    SegmentGrid(const Vec2* starts, const Vec2* ends, std::size_t m);

    std::size_t segments() const { return segments_; }

    // out[i]: the distance from points[i] to the nearest segment, i < n. Finite points
    // (InputError naming "points" otherwise); a distance beyond about 1e154 overflows to inf
    // (squared distances are compared).
    void distances(const Vec2* points, std::size_t n, double* out) const;

  private:
    double nearest(Vec2 p) const;

    std::size_t segments_;
    Vec2 origin_;  // the lower corner of the grid (the segments' bounding box)
    double h_;     // cell size
    double half_;  // half the longest piece
    std::int64_t nx_, ny_;
    std::vector<std::int64_t> cell_start_;  // pieces of cell c: cell_start_[c]..[c + 1]
    // The pieces, cell by cell: start, direction, 1 / |direction|^2 (0 for a point).
    std::vector<Vec2> a_, ab_;
    std::vector<double> inv_;
};

}  // namespace lianpu
