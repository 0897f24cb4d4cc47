#include "lianpu/flatten.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/simd.hpp"
#include "vec4.hpp"

namespace lianpu {

namespace {

using detail::V4, detail::I4, detail::F4, detail::splat4, detail::load4, detail::store4,
    detail::max4, detail::min4, detail::abs4, detail::sqrt4, detail::count4, detail::sqrtf4,
    detail::to_float4, detail::to_double4, detail::store_xy4;

// Target share of the tolerance for curvature-placed pieces: the chord error estimate
// kappa * len^2 / 8 is asymptotic, so aim a little below tol and let certification catch
// the rest.
constexpr double kPlacementShare = 0.8;
constexpr int kSamples = 16;  // samples of sqrt(curvature) per segment, a multiple of 4
static_assert(kSamples % 4 == 0, "whole V4s of samples");
constexpr int kMaxDepth = 60;  // bisections of one piece; 2^-60 is below double precision

LIANPU_INLINE double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
LIANPU_INLINE Vec2 lerp(Vec2 a, Vec2 b, double t) { return a + t * (b - a); }

// Roots of a t^2 + b t + c strictly inside (0, 1); returns how many.
LIANPU_INLINE int unit_roots(double a, double b, double c, double* roots) {
    int n = 0;
    const auto keep = [&](double r) {
        if (r > 0.0 && r < 1.0) roots[n++] = r;
    };
    const double scale = std::fabs(a) + std::fabs(b) + std::fabs(c);
    if (scale == 0.0) return 0;
    if (std::fabs(a) <= 1e-14 * scale) {
        if (b != 0.0) keep(-c / b);
        return n;
    }
    const double disc = b * b - 4.0 * a * c;
    if (disc < 0.0) return 0;
    const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
    keep(q / a);
    if (q != 0.0) keep(c / q);
    return n;
}

// The cubic restricted to [a, b], by the blossom (polar form).
LIANPU_INLINE void subcurve(const Vec2* p, double a, double b, Vec2 a_end, Vec2 b_end, Vec2* out) {
    const Vec2 q0 = lerp(p[0], p[1], a), q1 = lerp(p[1], p[2], a), q2 = lerp(p[2], p[3], a);
    const Vec2 r0 = lerp(q0, q1, a), r1 = lerp(q1, q2, a);  // f(a, a, .)
    const Vec2 s0 = lerp(q0, q1, b), s1 = lerp(q1, q2, b);  // f(a, b, .)
    out[0] = a_end;
    out[1] = lerp(r0, r1, b);  // f(a, a, b)
    out[2] = lerp(s0, s1, b);  // f(a, b, b)
    out[3] = b_end;
}

// A point of the cubic at t (De Casteljau).
LIANPU_INLINE Vec2 point_at(const Vec2* p, double t) {
    const Vec2 q0 = lerp(p[0], p[1], t), q1 = lerp(p[1], p[2], t), q2 = lerp(p[2], p[3], t);
    return lerp(lerp(q0, q1, t), lerp(q1, q2, t), t);
}

// sqrt(curvature) * speed = sqrt(|B' x B''| / |B'|), the density of optimal points, at the
// midpoints t = (k + 1/2) / kSamples of kSamples equal intervals, four at a time. Midpoints
// rather than interval ends: a cusp at an end (where the density is infinite) is never
// sampled, and the midpoint rule is the more accurate one for smooth densities. The square
// roots and the division are in single precision: the density only places points (their
// pieces are certified in double precision afterwards), and these three operations, in
// double precision, were the segment's slowest part (the divider's throughput).
LIANPU_INLINE void point_density(const Vec2* p, double* density) {
    const Vec2 a = p[1] - p[0], b = p[2] - p[1], c = p[3] - p[2];
    const Vec2 bb = b - a, cc = c - b;  // second differences
    for (int k = 0; k < kSamples; k += 4) {
        const V4 t = (V4{0.5, 1.5, 2.5, 3.5} + double(k)) * (1.0 / kSamples), u = 1.0 - t;
        // B' / 3 and B'' / 6: the factors cancel up to sqrt(2), folded in below.
        const V4 d1x = u * u * a.x + 2.0 * u * t * b.x + t * t * c.x;
        const V4 d1y = u * u * a.y + 2.0 * u * t * b.y + t * t * c.y;
        const V4 d2x = u * bb.x + t * cc.x, d2y = u * bb.y + t * cc.y;
        // Both below 2^68 once coordinates are below 2^32 (see exact_scale): no overflow.
        const F4 speed = sqrtf4(to_float4(d1x * d1x + d1y * d1y));
        const F4 cr = to_float4(abs4(d1x * d2y - d1y * d2x));
        // |3 B'/3 x 6 B''/6| / |3 B'/3| = 6 |cr| / speed; cr = 0 where speed = 0.
        const F4 least = F4{} + std::numeric_limits<float>::min();
        store4(density + k, to_double4(sqrtf4(6.0f * cr / (speed > least ? speed : least))));
    }
}

// chord_distance_bound, inlined into the clones of flatten_cubics.
LIANPU_INLINE double chord_bound(const Vec2* p) {
    const Vec2 c = p[3] - p[0];
    const double len2 = glm::dot(c, c);
    const Vec2 q1 = p[1] - p[0], q2 = p[2] - p[0];
    const double extent2 = std::max({glm::dot(q1, q1), glm::dot(q2, q2), len2});
    if (!(len2 > 1e-24 * extent2)) return std::sqrt(extent2);  // point-like chord: hull bound
    // Distances from the chord's line times |c|, and positions along it times |c|.
    const double n1 = cross(c, q1), n2 = cross(c, q2);
    const double e1 = glm::dot(c, q1), e2 = glm::dot(c, q2);
    const bool within = e1 >= 0.0 && e1 <= len2 && e2 >= 0.0 && e2 <= len2;
    const double len = std::sqrt(len2);
    // Signed distance from the line: h(t) = 3 (1-t) t ((1-t) d1 + t d2), d_k = n_k / |c|.
    const double d1 = n1 / len, d2 = n2 / len;
    double h_max = 0.0, roots[2];
    const int nh = unit_roots(3.0 * (d1 - d2), 2.0 * d2 - 4.0 * d1, d1, roots);
    for (int k = 0; k < nh; ++k) {
        const double t = roots[k], w = 1.0 - t;
        h_max = std::max(h_max, std::fabs(3.0 * w * t * (w * d1 + t * d2)));
    }
    if (within) return h_max;  // the convex hull keeps the curve between the chord's ends
    // Position along the chord: the cubic with coefficients 0, g1, g2, len; find how far it
    // overshoots [0, len].
    const double g1 = e1 / len, g2 = e2 / len;
    const double a0 = g1, a1 = g2 - g1, a2 = len - g2;  // derivative / 3, Bernstein form
    double over = 0.0;
    const int ng = unit_roots(a0 - 2.0 * a1 + a2, 2.0 * (a1 - a0), a0, roots);
    for (int k = 0; k < ng; ++k) {
        const double t = roots[k], w = 1.0 - t;
        const double g = 3.0 * w * w * t * g1 + 3.0 * w * t * t * g2 + t * t * t * len;
        over = std::max({over, -g, g - len});
    }
    return std::sqrt(h_max * h_max + over * over);
}

LIANPU_INLINE double absolute(double a) { return std::fabs(a); }
LIANPU_INLINE V4 absolute(V4 a) { return abs4(a); }
LIANPU_INLINE double larger(double a, double b) { return a > b ? a : b; }
LIANPU_INLINE V4 larger(V4 a, V4 b) { return max4(a, b); }
LIANPU_INLINE double smaller(double a, double b) { return a < b ? a : b; }
LIANPU_INLINE V4 smaller(V4 a, V4 b) { return min4(a, b); }

// A cheap sufficient test that the cubic Q0..Q3 lies within tol of its chord c = Q3 - Q0,
// from n_k = c x (Q_k - Q0), e_k = c . (Q_k - Q0) and len2 = |c|^2, for one piece (T =
// double) or four (T = V4); no square root, no branch. With B1 = 3t(1-t)^2 and B2 =
// 3t^2(1-t), both at most 4/9 and summing to at most 3/4:
// - the distance from the chord's line is |B1 d1 + B2 d2| (d_k = n_k / |c|), at most
//   3/4 max |d_k| and 4/9 (|d1| + |d2|) when d1 and d2 share a sign, and 4/9 max |d_k|
//   when they do not;
// - the position along the chord falls short of 0 by at most 4/9 (max(0, -g1) +
//   max(0, -g2)) and passes |c| by at most 4/9 (max(0, g1 - |c|) + max(0, g2 - |c|))
//   (g_k = e_k / |c|);
// and the distance from the chord is at most the root of the sum of their squares. All of
// it times |c|, so that no division is needed either.
template <typename T>
LIANPU_INLINE auto fast_test(T n1, T n2, T e1, T e2, T len2, double tol2) {
    constexpr double kPeak = 4.0 / 9.0;
    const T a1 = absolute(n1), a2 = absolute(n2), most = larger(a1, a2);
    const T line = n1 * n2 >= 0.0 ? smaller(0.75 * most, kPeak * (a1 + a2)) : kPeak * most;
    const T zero{};
    const T under = larger(zero, -e1) + larger(zero, -e2);
    const T past = larger(zero, e1 - len2) + larger(zero, e2 - len2);
    const T along = kPeak * larger(under, past);
    return (line * line + along * along <= tol2 * len2) & (len2 > 0.0);
}

LIANPU_INLINE bool fast_within_tolerance(const Vec2* p, double tol) {
    const Vec2 c = p[3] - p[0], q1 = p[1] - p[0], q2 = p[2] - p[0];
    return fast_test(cross(c, q1), cross(c, q2), glm::dot(c, q1), glm::dot(c, q2), glm::dot(c, c),
                     tol * tol);
}

LIANPU_INLINE bool within_tolerance_inline(const Vec2* p, double tol) {
    return fast_within_tolerance(p, tol) || chord_bound(p) <= tol;
}

}  // namespace

Vec2 cubic_point(const Vec2* p, double t) { return point_at(p, t); }

double chord_distance_bound(const Vec2* p) { return chord_bound(p); }

bool within_tolerance(const Vec2* p, double tol) { return within_tolerance_inline(p, tol); }

namespace {

// The output, written in place through plain pointers into its block (points, then t,
// then segment, each `capacity` long), so that the per-point work has no capacity check.
struct Output {
    Flattening& f;
    std::size_t size = 0, capacity = 0;
    Vec2* points = nullptr;
    double* t = nullptr;
    std::int64_t* segment = nullptr;

    // `estimate()`: the whole output's likely size, asked only when it must grow.
    template <typename Estimate>
    LIANPU_INLINE void ensure(std::size_t more, const Estimate& estimate) {
        if (size + more > capacity) grow(std::max(size + more, estimate()));
    }
    void grow(std::size_t to) {
        const std::size_t cap = std::max(to, capacity + capacity / 2);
        static_assert(sizeof(Vec2) + sizeof(double) + sizeof(std::int64_t) == 32 &&
                          alignof(Vec2) <= alignof(std::max_align_t),
                      "the block holds the three arrays back to back, each aligned");
        void* block = std::malloc(32 * cap);
        if (!block) throw std::bad_alloc();
        auto* new_points = static_cast<Vec2*>(block);
        auto* new_t = reinterpret_cast<double*>(new_points + cap);
        auto* new_segment = reinterpret_cast<std::int64_t*>(new_t + cap);
        if (size) {
            std::memcpy(new_points, points, size * sizeof *points);
            std::memcpy(new_t, t, size * sizeof *t);
            std::memcpy(new_segment, segment, size * sizeof *segment);
        }
        f.block.reset(block);
        points = new_points, t = new_t, segment = new_segment, capacity = cap;
    }
    LIANPU_INLINE void emit(std::size_t s, double t_at, Vec2 point) {
        points[size] = point, segment[size] = static_cast<std::int64_t>(s), t[size] = t_at;
        ++size;
    }
    void finish() { f.points = {points, size}, f.t = {t, size}, f.segment = {segment, size}; }
};

// A grow-only scratch array of doubles, reused from segment to segment.
struct Scratch {
    std::unique_ptr<double[]> data;
    std::size_t capacity = 0;
    double* at_least(std::size_t n) {
        if (n > capacity) data.reset(new double[capacity = std::max(n, 2 * capacity)]);
        return data.get();
    }
};

// Where a segment's cuts go, worked out ahead of the segment (see kBatch).
struct Plan {
    double cumulative[kSamples];  // sums of the density before each sample interval
    double ends[kSamples];        // ... and after it, but +inf after the last
    double density[kSamples];
    double step = 0.0;  // of the sum between cuts, for placed cuts
    std::size_t pieces = 1;
    bool uniform = false;  // cuts at q / pieces
};

// Segments planned at a time: the density samples, their sums and the piece count of a
// segment form a long chain of dependent operations (square roots, a division, a running
// sum), and a segment's cuts, points and tests another one after it. Planned in a separate
// loop, the chains of several segments overlap instead of following one another.
constexpr std::size_t kBatch = 16;

// The plan of the cubic p (scaled) with Wang's bound `wang`.
LIANPU_INLINE void plan_cuts(const Vec2* p, double tol, double wang, double pieces_per_sum,
                             Plan& plan) {
    plan.pieces = 1, plan.uniform = false;
    if (fast_within_tolerance(p, tol)) return;
    // Curvature placement: cuts at equal shares of the integral of sqrt(curvature) ds,
    // capped by Wang's bound.
    point_density(p, plan.density);
    double sum = 0.0;
    for (int k = 0; k < kSamples; ++k) {
        plan.cumulative[k] = sum;
        sum += plan.density[k];
        plan.ends[k] = sum;
    }
    plan.ends[kSamples - 1] = std::numeric_limits<double>::infinity();
    const double wanted = sum * pieces_per_sum;  // sum = kSamples * the integral
    if (!(wanted < wang)) {
        plan.uniform = true;
        plan.pieces = std::max<std::size_t>(1, static_cast<std::size_t>(wang));
    } else if (wanted > 1.0) {
        const double count = std::ceil(wanted);
        plan.pieces = static_cast<std::size_t>(count);
        plan.step = sum / count;
    }
}

// A power of two that brings the largest coordinate below 2^32: scaling by it is exact, and
// it keeps the products below from overflowing for coordinates up to the largest double
// (fourth powers of coordinates in the fast tests, squares in the single-precision part of
// point_density). An even power, so that square roots of scaled squares scale exactly too:
// the flattening of curves scaled by 4^k is then exactly the scaled flattening.
LIANPU_INLINE double exact_scale(double extent) {
    int excess = std::ilogb(extent) - 31;
    excess += excess & 1;
    return excess > 0 ? std::ldexp(1.0, -excess) : 1.0;
}

// The cubic c[0..3] scaled by exact_scale's factor (exactly: a power of two).
LIANPU_INLINE std::array<Vec2, 4> scaled(const Vec2* c, double scale) {
    return {c[0] * scale, c[1] * scale, c[2] * scale, c[3] * scale};
}

}  // namespace

LIANPU_HOT Flattening flatten_cubics(const Vec2* ctrl, std::size_t segments, double tol) {
    if (!(tol > 0.0) || !std::isfinite(tol))
        fail("tol", "expected a positive finite tolerance in canvas units, got " + repr(tol));
    // Finiteness and the largest coordinate, four doubles at a time (4 * segments points
    // are 8 * segments doubles).
    const auto* flat = reinterpret_cast<const double*>(ctrl);
    V4 largest = splat4(1.0);
    I4 finite = I4{} - 1;
    for (std::size_t q = 0; q < 8 * segments; q += 4) {
        const V4 v = abs4(load4(flat + q));
        finite &= v <= std::numeric_limits<double>::max();  // false for NaN and infinities
        largest = max4(largest, v);
    }
    if (count4(finite) != 4)
        for (std::size_t q = 0; q < 4 * segments; ++q)
            if (!std::isfinite(ctrl[q].x) || !std::isfinite(ctrl[q].y))
                fail("ctrl", "expected finite control points, got a non-finite value in "
                             "segment " +
                                 std::to_string(q / 4) + ", control point " +
                                 std::to_string(q % 4));
    const double extent =
        std::max(std::max(largest[0], largest[1]), std::max(largest[2], largest[3]));
    // Below this, rounding in the coordinates themselves exceeds the tolerance.
    const double min_tol = 1e-9 * extent;
    if (tol < min_tol)
        fail("tol", "expected at least " + repr(min_tol) +
                        " (1e-9 of the largest coordinate), got " + repr(tol));
    // Everything below works on coordinates (and tol) scaled by `scale`, and scales the
    // points it emits back: bit for bit what an unscaled computation that never overflows
    // would give.
    const double scale = exact_scale(extent), unscale = 1.0 / scale;
    tol *= scale;

    // Wang's bound: n uniform pieces with n^2 >= 3 * 2 / 8 * max |second difference| / tol
    // are always within tol. It caps the placement below (where sampling sqrt(kappa) goes
    // wrong: near cusps, or with tiny coordinates), which never places more pieces, so
    // summed over the segments it also sizes the output, allocated once: memory that grows
    // is copied, and comes back from the allocator in fresh pages that fault on first
    // touch, which costs more than flattening into them. Since tol >= 1e-9 of the largest
    // coordinate, wang < sqrt(0.75 * 4 sqrt(2) * 1e9) < 7e4 per segment; the reservation
    // stops at a million points (bisection, or more, then grows it).
    Scratch wang_buf;
    double* wangs = wang_buf.at_least(segments);
    double bound = 0.0;
    for (std::size_t s = 0; s < segments; ++s) {
        const auto q = scaled(ctrl + 4 * s, scale);
        const Vec2 a = q[2] - 2.0 * q[1] + q[0], b = q[3] - 2.0 * q[2] + q[1];
        const double second = std::sqrt(std::max(glm::dot(a, a), glm::dot(b, b)));
        wangs[s] = std::ceil(std::sqrt(0.75 * second / tol));
        bound += std::max(wangs[s], 1.0) + 1.0;
    }
    Flattening out;
    Output o{out};
    o.grow(static_cast<std::size_t>(std::min(bound, std::max(8.0 * segments, 1e6))) + 8);
    // The estimate of the whole output should it grow: what the segments so far needed on
    // average, for all of them, plus a quarter.
    std::size_t s = 0;
    const auto estimate = [&] { return o.size + (o.size / (s + 1) + 2) * (segments - s) * 5 / 4; };

    // Sizes that do not depend on the segment.
    const V4 lanes = V4{0.0, 1.0, 2.0, 3.0};
    const double tol2 = tol * tol;
    const double pieces_per_sum = 1.0 / (kSamples * std::sqrt(8.0 * kPlacementShare * tol));
    // Per-segment scratch: the placed parameters, then the curve's points and derivatives
    // there (structure of arrays, four pieces per vector), and each piece's fast test.
    Scratch ts_buf, xs_buf, ys_buf, dxs_buf, dys_buf, pass_buf;
    struct Piece {
        double a, b;
        Vec2 pa, pb;
        int depth;
    };
    // Bisection is depth-first with the left half on top, so the stack never holds more
    // than one piece per level.
    std::array<Piece, kMaxDepth + 2> stack;
    std::array<Plan, kBatch> plans;
    std::size_t path_start = 0;
    for (s = 0; s < segments; ++s) {
        const Vec2* original = ctrl + 4 * s;
        const bool continues = s + 1 < segments && ctrl[4 * (s + 1)] == original[3];
        if (s > 0 && ctrl[4 * s] != ctrl[4 * s - 1]) path_start = s;
        const bool closes = !continues && original[3] == ctrl[4 * path_start];
        const auto p = scaled(original, scale);

        if (s % kBatch == 0)
            for (std::size_t b = s; b < std::min(s + kBatch, segments); ++b) {
                plan_cuts(scaled(ctrl + 4 * b, scale).data(), tol, wangs[b], pieces_per_sum,
                          plans[b - s]);
            }
        const Plan& plan = plans[s % kBatch];
        std::size_t pieces = plan.pieces;
        // Room for the parameters, rounded up to whole vectors of pieces, plus one.
        double* ts = ts_buf.at_least(pieces + 9);
        ts[0] = 0.0;
        if (plan.uniform) {
            for (std::size_t q = 1; q < pieces; ++q) ts[q] = double(q) / double(pieces);
        } else if (pieces > 1) {
            // Cut q sits where the cumulative density reaches v = q * step, in the sample
            // interval k with cumulative[k] < v <= ends[k]: k counts the interval ends
            // below v, found four at a time without a branch (a walk along the intervals
            // would branch on every cut). The cuts do not depend on each other; their order
            // is checked below.
            V4 ends[kSamples / 4];
            for (int j = 0; j < kSamples / 4; ++j) ends[j] = load4(plan.ends + 4 * j);
            for (std::size_t q = 1; q < pieces; ++q) {
                const double v = q * plan.step;
                I4 below = I4{};
                for (int j = 0; j < kSamples / 4; ++j) below += ends[j] < v;
                const int k = count4(below);
                ts[q] = (k + (v - plan.cumulative[k]) / plan.density[k]) * (1.0 / kSamples);
            }
        }
        ts[pieces] = 1.0;

        std::size_t blocks;
        double *xs, *ys, *dxs, *dys, *pass;
        I4 failed;
        for (;;) {
            // Points and derivatives at the cuts, in power form: B(t) = P0 + t (c1 + t (c2 +
            // t c3)), four at a time, over whole vectors of pieces (parameters past the end
            // repeat t = 1; their pieces are masked off below).
            blocks = (pieces + 3) / 4;
            const std::size_t evaluated = 4 * blocks + 4;
            for (std::size_t k = pieces + 1; k < evaluated; ++k) ts[k] = 1.0;
            xs = xs_buf.at_least(evaluated), ys = ys_buf.at_least(evaluated);
            dxs = dxs_buf.at_least(evaluated), dys = dys_buf.at_least(evaluated);
            pass = pass_buf.at_least(4 * blocks);
            const Vec2 c1 = 3.0 * (p[1] - p[0]), c2 = 3.0 * (p[2] - 2.0 * p[1] + p[0]);
            const Vec2 c3 = p[3] - p[0] + 3.0 * (p[1] - p[2]);
            for (std::size_t k = 0; k < evaluated; k += 4) {
                const V4 t = load4(ts + k);
                store4(xs + k, p[0].x + t * (c1.x + t * (c2.x + t * c3.x)));
                store4(ys + k, p[0].y + t * (c1.y + t * (c2.y + t * c3.y)));
                store4(dxs + k, c1.x + t * (2.0 * c2.x + 3.0 * t * c3.x));
                store4(dys + k, c1.y + t * (2.0 * c2.y + 3.0 * t * c3.y));
            }
            xs[pieces] = p[3].x, ys[pieces] = p[3].y;  // exactly, as xs[0], ys[0] are
            // The fast test on every placed piece, four at a time. The piece [a, b] is the
            // cubic with control points Q0 = B(a), Q1 = Q0 + h/3 B'(a), Q2 = Q3 - h/3 B'(b),
            // Q3 = B(b). And the order of the cuts: a < b for every piece.
            failed = I4{};
            I4 disorder = I4{};
            for (std::size_t k = 0; k < 4 * blocks; k += 4) {
                const V4 a = load4(ts + k), b = load4(ts + k + 1), h3 = (b - a) * (1.0 / 3.0);
                const V4 cx = load4(xs + k + 1) - load4(xs + k);
                const V4 cy = load4(ys + k + 1) - load4(ys + k);
                const V4 q1x = h3 * load4(dxs + k), q1y = h3 * load4(dys + k);
                const V4 q2x = cx - h3 * load4(dxs + k + 1), q2y = cy - h3 * load4(dys + k + 1);
                // (The comparisons' lanes are long, I4's long long: the same bits.)
                const I4 ok =
                    (I4)fast_test(cx * q1y - cy * q1x, cx * q2y - cy * q2x, cx * q1x + cy * q1y,
                                  cx * q2x + cy * q2y, cx * cx + cy * cy, tol2);
                const I4 real = lanes + double(k) < double(pieces);
                failed |= real & ~ok;
                disorder |= real & ~(a < b);  // NaN too
                store4(pass + k, ok ? splat4(1.0) : splat4(0.0));
            }
            if (count4(disorder) == 0) break;
            // Rounding (or a zero density) broke the order of the cuts: drop the cuts out of
            // order (and any NaN), then evaluate again.
            std::size_t kept = 1;
            for (std::size_t q = 1; q < pieces; ++q)
                if (ts[q] > ts[kept - 1] && ts[q] < 1.0) ts[kept++] = ts[q];
            pieces = kept;
            ts[pieces] = 1.0;
        }

        // Emit left to right: every piece's start, then the segment's end where the
        // sub-path is open and ends here.
        o.ensure(4 * blocks + 1, estimate);
        if (count4(failed) == 0) {
            // The common case: every piece passed, so the output is the cuts themselves.
            Vec2* out_points = o.points + o.size;
            for (std::size_t k = 0; k < 4 * blocks; k += 4) {
                const V4 x = load4(xs + k) * unscale, y = load4(ys + k) * unscale;
                store_xy4(&out_points[k].x, x, y);
                store4(o.t + o.size + k, load4(ts + k));
            }
            const I4 index = I4{} + static_cast<long long>(s);
            for (std::size_t k = 0; k < 4 * blocks; k += 4)
                std::memcpy(o.segment + o.size + k, &index, sizeof index);
            o.size += pieces;
        } else {
            // Pieces that failed the fast test get the exact bound, then bisection.
            for (std::size_t k = 0; k < pieces; ++k) {
                const Vec2 pa(xs[k], ys[k]), pb(xs[k + 1], ys[k + 1]);
                if (pass[k] != 0.0) {
                    o.ensure(1, estimate);
                    o.emit(s, ts[k], pa * unscale);
                    continue;
                }
                const double h3 = (ts[k + 1] - ts[k]) / 3.0;
                const Vec2 q[4] = {pa, pa + h3 * Vec2(dxs[k], dys[k]),
                                   pb - h3 * Vec2(dxs[k + 1], dys[k + 1]), pb};
                if (chord_bound(q) <= tol) {
                    o.ensure(1, estimate);
                    o.emit(s, ts[k], pa * unscale);
                    continue;
                }
                int top = 0;
                stack[top++] = {ts[k], ts[k + 1], pa, pb, 0};
                while (top > 0) {
                    const Piece piece = stack[--top];
                    Vec2 sub[4];
                    subcurve(p.data(), piece.a, piece.b, piece.pa, piece.pb, sub);
                    if (within_tolerance_inline(sub, tol)) {
                        o.ensure(1, estimate);
                        o.emit(s, piece.a, piece.pa * unscale);
                        continue;
                    }
                    if (piece.depth >= kMaxDepth)
                        fail("tol", "segment " + std::to_string(s) + " could not be flattened to " +
                                        repr(tol * unscale) + " within double precision");
                    const double mid = 0.5 * (piece.a + piece.b);
                    const Vec2 pm = point_at(p.data(), mid);
                    stack[top++] = {mid, piece.b, pm, piece.pb, piece.depth + 1};
                    stack[top++] = {piece.a, mid, piece.pa, pm, piece.depth + 1};
                }
            }
            o.ensure(1, estimate);
        }
        if (!continues && !closes) o.emit(s, 1.0, original[3]);
    }
    o.finish();
    return out;
}

}  // namespace lianpu
