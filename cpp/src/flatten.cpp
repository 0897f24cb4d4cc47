#include "lianpu/flatten.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/simd.hpp"

namespace lianpu {

namespace {

// Target share of the tolerance for curvature-placed pieces: the chord error estimate
// kappa * len^2 / 8 is asymptotic, so aim a little below tol and let certification catch
// the rest.
constexpr double kPlacementShare = 0.8;
constexpr int kSamples = 16;  // samples of sqrt(curvature) per segment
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
LIANPU_INLINE void subcurve(const Vec2* p, double a, double b, Vec2 a_end, Vec2 b_end,
                            Vec2* out) {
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

// Samples of sqrt(curvature) * speed = sqrt(|B' x B''| / |B'|), the density of optimal
// points, at t = k / (count - 1). Plain arrays so that the loop vectorises.
LIANPU_INLINE void point_density(const Vec2* p, int count, double* density) {
    const Vec2 a = p[1] - p[0], b = p[2] - p[1], c = p[3] - p[2];
    const Vec2 bb = b - a, cc = c - b;  // second differences
    for (int k = 0; k < count; ++k) {
        const double t = double(k) / (count - 1), u = 1.0 - t;
        // B' / 3 and B'' / 6: the factors cancel up to sqrt(2), folded in below.
        const double d1x = u * u * a.x + 2.0 * u * t * b.x + t * t * c.x;
        const double d1y = u * u * a.y + 2.0 * u * t * b.y + t * t * c.y;
        const double d2x = u * bb.x + t * cc.x, d2y = u * bb.y + t * cc.y;
        const double speed = std::sqrt(d1x * d1x + d1y * d1y);
        const double cr = std::fabs(d1x * d2y - d1y * d2x);
        // |3 B'/3 x 6 B''/6| / |3 B'/3| = 6 |cr| / speed.
        density[k] = std::sqrt(6.0 * cr / std::max(speed, 1e-300));  // cr = 0 at speed 0
    }
}

}  // namespace

Vec2 cubic_point(const Vec2* p, double t) { return point_at(p, t); }

double chord_distance_bound(const Vec2* p) {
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

// A cheap sufficient test, with no square root: the distance from the chord's line is at
// most 3/4 max(|d1|, |d2|) (equality for a parabola, which short pieces of smooth curves
// nearly are), and the convex hull keeps the curve between the chord's ends when the inner
// control points project inside it.
LIANPU_INLINE bool fast_within_tolerance(const Vec2* p, double tol) {
    const Vec2 c = p[3] - p[0], q1 = p[1] - p[0], q2 = p[2] - p[0];
    const double len2 = glm::dot(c, c);
    const double e1 = glm::dot(c, q1), e2 = glm::dot(c, q2);
    const double n = 0.75 * std::max(std::fabs(cross(c, q1)), std::fabs(cross(c, q2)));
    return e1 >= 0.0 && e1 <= len2 && e2 >= 0.0 && e2 <= len2 && n * n <= tol * tol * len2 &&
           len2 > 0.0;
}

LIANPU_INLINE bool within_tolerance_inline(const Vec2* p, double tol) {
    return fast_within_tolerance(p, tol) || chord_distance_bound(p) <= tol;
}

bool within_tolerance(const Vec2* p, double tol) { return within_tolerance_inline(p, tol); }

LIANPU_HOT Flattening flatten_cubics(const Vec2* ctrl, std::size_t segments, double tol) {
    if (!(tol > 0.0) || !std::isfinite(tol))
        fail("tol", "expected a positive finite tolerance in canvas units, got " +
                        std::to_string(tol));
    double extent = 1.0;
    for (std::size_t q = 0; q < 4 * segments; ++q) {
        if (!std::isfinite(ctrl[q].x) || !std::isfinite(ctrl[q].y))
            fail("ctrl", "expected finite control points, got a non-finite value in segment " +
                             std::to_string(q / 4) + ", control point " +
                             std::to_string(q % 4));
        extent = std::max({extent, std::fabs(ctrl[q].x), std::fabs(ctrl[q].y)});
    }
    // Below this, rounding in the coordinates themselves exceeds the tolerance.
    const double min_tol = 1e-9 * extent;
    if (tol < min_tol)
        fail("tol", "expected at least " + std::to_string(min_tol) +
                        " (1e-9 of the largest coordinate), got " + std::to_string(tol));

    Flattening out;
    out.points.reserve(segments * 8), out.segment.reserve(segments * 8), out.t.reserve(segments * 8);
    const auto emit = [&](std::size_t s, double t, Vec2 point) {
        out.points.push_back(point);
        out.segment.push_back(static_cast<std::int64_t>(s));
        out.t.push_back(t);
    };

    std::size_t path_start = 0;
    // Per-segment scratch, reused: the placed parameters, the curve's points and
    // derivatives there (structure of arrays, so the loops over pieces vectorise), and
    // which pieces pass the fast test.
    std::vector<double> ts, xs, ys, dxs, dys;
    std::vector<unsigned char> pass;
    struct Piece {
        double a, b;
        Vec2 pa, pb;
        int depth;
    };
    // Bisection is depth-first with the left half on top, so the stack never holds more
    // than one piece per level.
    std::array<Piece, kMaxDepth + 2> stack;
    for (std::size_t s = 0; s < segments; ++s) {
        const Vec2* p = ctrl + 4 * s;
        const bool continues = s + 1 < segments && ctrl[4 * (s + 1)] == p[3];
        if (s > 0 && ctrl[4 * s] != ctrl[4 * s - 1]) path_start = s;
        const bool closes = !continues && p[3] == ctrl[4 * path_start];

        // Curvature placement: equal shares of the integral of sqrt(curvature) ds.
        ts.assign(1, 0.0);
        if (!fast_within_tolerance(p, tol)) {
            double density[kSamples + 1], cumulative[kSamples + 1];
            point_density(p, kSamples + 1, density);
            cumulative[0] = 0.0;
            for (int k = 1; k <= kSamples; ++k)
                cumulative[k] = cumulative[k - 1] + 0.5 * (density[k - 1] + density[k]) / kSamples;
            const double total = cumulative[kSamples];
            const double wanted = total / std::sqrt(8.0 * kPlacementShare * tol);
            // Wang's bound: n uniform pieces with n^2 >= 3 * 2 / 8 * max |second difference|
            // / tol are always within tol. It caps the estimate where sampling sqrt(kappa)
            // goes wrong (near cusps, or with tiny coordinates), and bounds the output.
            const double second = std::max(glm::length(p[2] - 2.0 * p[1] + p[0]),
                                           glm::length(p[3] - 2.0 * p[2] + p[1]));
            const double wang = std::ceil(std::sqrt(0.75 * second / tol));
            if (!(wanted < wang)) {
                for (double q = 1; q < wang; ++q) ts.push_back(q / wang);
            } else if (wanted > 1.0) {
                // Cut q of `pieces` sits where the cumulative density reaches q * step; walk
                // the sample intervals once, placing the cuts that fall in each.
                const double pieces = std::ceil(wanted), step = total / pieces;
                double q = 1.0;
                for (int k = 0; k < kSamples && q < pieces; ++k) {
                    const double span = cumulative[k + 1] - cumulative[k];
                    if (!(span > 0.0)) continue;
                    const double inv = 1.0 / (span * kSamples);
                    for (; q < pieces && q * step <= cumulative[k + 1]; ++q) {
                        const double t = k / double(kSamples) + (q * step - cumulative[k]) * inv;
                        if (t > ts.back() && t < 1.0) ts.push_back(t);
                    }
                }
            }
        }
        ts.push_back(1.0);

        // Points and derivatives at the cuts, in power form: B(t) = P0 + t (c1 + t (c2 +
        // t c3)). The ends are the control points themselves, exactly.
        const std::size_t n = ts.size();
        xs.resize(n), ys.resize(n), dxs.resize(n), dys.resize(n), pass.resize(n);
        const Vec2 c1 = 3.0 * (p[1] - p[0]), c2 = 3.0 * (p[2] - 2.0 * p[1] + p[0]);
        const Vec2 c3 = p[3] - p[0] + 3.0 * (p[1] - p[2]);
        for (std::size_t k = 0; k < n; ++k) {
            const double t = ts[k];
            xs[k] = p[0].x + t * (c1.x + t * (c2.x + t * c3.x));
            ys[k] = p[0].y + t * (c1.y + t * (c2.y + t * c3.y));
            dxs[k] = c1.x + t * (2.0 * c2.x + 3.0 * t * c3.x);
            dys[k] = c1.y + t * (2.0 * c2.y + 3.0 * t * c3.y);
        }
        xs[n - 1] = p[3].x, ys[n - 1] = p[3].y;
        // The fast test on every placed piece at once. The piece [a, b] is the cubic with
        // control points Q0 = B(a), Q1 = Q0 + h/3 B'(a), Q2 = Q3 - h/3 B'(b), Q3 = B(b).
        const double tol2 = tol * tol;
        for (std::size_t k = 0; k + 1 < n; ++k) {
            const double h3 = (ts[k + 1] - ts[k]) / 3.0;
            const double cx = xs[k + 1] - xs[k], cy = ys[k + 1] - ys[k];
            const double q1x = h3 * dxs[k], q1y = h3 * dys[k];
            const double q2x = cx - h3 * dxs[k + 1], q2y = cy - h3 * dys[k + 1];
            const double len2 = cx * cx + cy * cy;
            const double e1 = cx * q1x + cy * q1y, e2 = cx * q2x + cy * q2y;
            const double n1 = std::fabs(cx * q1y - cy * q1x), n2 = std::fabs(cx * q2y - cy * q2x);
            const double nmax = 0.75 * std::max(n1, n2);
            pass[k] = (e1 >= 0.0) & (e1 <= len2) & (e2 >= 0.0) & (e2 <= len2) &
                      (nmax * nmax <= tol2 * len2) & (len2 > 0.0);
        }

        // Emit left to right; pieces that fail the fast test get the exact bound, then
        // bisection.
        for (std::size_t k = 0; k + 1 < n; ++k) {
            const Vec2 pa(xs[k], ys[k]), pb(xs[k + 1], ys[k + 1]);
            if (pass[k]) {
                emit(s, ts[k], pa);
                continue;
            }
            const double h3 = (ts[k + 1] - ts[k]) / 3.0;
            const Vec2 q[4] = {pa, pa + h3 * Vec2(dxs[k], dys[k]),
                               pb - h3 * Vec2(dxs[k + 1], dys[k + 1]), pb};
            if (chord_distance_bound(q) <= tol) {
                emit(s, ts[k], pa);
                continue;
            }
            int top = 0;
            stack[top++] = {ts[k], ts[k + 1], pa, pb, 0};
            while (top > 0) {
                const Piece piece = stack[--top];
                Vec2 sub[4];
                subcurve(p, piece.a, piece.b, piece.pa, piece.pb, sub);
                if (within_tolerance_inline(sub, tol)) {
                    emit(s, piece.a, piece.pa);
                    continue;
                }
                if (piece.depth >= kMaxDepth)
                    fail("tol", "segment " + std::to_string(s) + " could not be flattened to " +
                                    std::to_string(tol) + " within double precision");
                const double mid = 0.5 * (piece.a + piece.b);
                const Vec2 pm = point_at(p, mid);
                stack[top++] = {mid, piece.b, pm, piece.pb, piece.depth + 1};
                stack[top++] = {piece.a, mid, piece.pa, pm, piece.depth + 1};
            }
        }
        if (!continues && !closes) emit(s, 1.0, p[3]);
    }
    return out;
}

}  // namespace lianpu
