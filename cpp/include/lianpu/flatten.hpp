// Adaptive flattening of cubic Bézier segments into polylines with a guaranteed tolerance.
//
// Guarantee: every point of every curve lies within `tol` of the polyline, and every
// polyline vertex is a point of the curve (evaluated by De Casteljau at its parameter).
// Points are first placed where curvature needs them (equal shares of the integral of
// sqrt(curvature) ds, which is optimal for small tolerances), then every piece is certified
// with a rigorous bound on its distance from its chord and bisected until it passes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>

#include "vec2.hpp"

namespace lianpu {

// The output: three arrays of equal length in one block of memory (malloc'd). The binding
// hands the block to NumPy as it is, and one block goes back to the allocator, and comes
// out of it again, as a whole: three separate ones, call after call, can make glibc trim
// its heap and refill it, and the page faults on the fresh memory cost more than the
// flattening.
struct Flattening {
    // `size` elements of the block.
    template <typename T>
    struct Run {
        T* first = nullptr;
        std::size_t count = 0;
        T* begin() const { return first; }
        T* end() const { return first + count; }
        T* data() const { return first; }
        std::size_t size() const { return count; }
        T& operator[](std::size_t k) const { return first[k]; }
        T& front() const { return first[0]; }
        T& back() const { return first[count - 1]; }
    };
    Run<Vec2> points;
    Run<std::int64_t> segment;  // index of the segment each point lies on
    Run<double> t;              // its parameter on that segment
    std::unique_ptr<void, void (*)(void*)> block{nullptr, std::free};  // all three
};

// ctrl holds `segments` cubics of 4 control points each. Segment s + 1 continues segment s
// when its first control point equals the last of s exactly: the shared point is emitted
// once, as (s + 1, t = 0). A sub-path whose end equals its start exactly is closed: its
// closing point is not repeated. Open sub-paths end with their last segment's t = 1 point.
Flattening flatten_cubics(const Vec2* ctrl, std::size_t segments, double tol);

// A rigorous upper bound on the distance from any point of the cubic p[0..3] to its chord
// p[0]p[3]: exact distance from the chord's line, plus any overshoot past its ends.
double chord_distance_bound(const Vec2* p);

// Whether every point of the cubic p[0..3] lies within tol of its chord (a cheap sufficient
// test, then chord_distance_bound).
bool within_tolerance(const Vec2* p, double tol);

// A point of the cubic p[0..3] at parameter t (De Casteljau).
Vec2 cubic_point(const Vec2* p, double t);

}  // namespace lianpu
