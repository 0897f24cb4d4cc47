#include "lianpu/flatten.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"

namespace lianpu {

namespace {

// Target share of the tolerance for curvature-placed pieces: the chord error estimate
// kappa * len^2 / 8 is asymptotic, so aim a little below tol and let certification catch
// the rest.
constexpr double kPlacementShare = 0.8;
constexpr int kSamples = 16;  // samples of sqrt(curvature) per segment
constexpr int kMaxDepth = 60;  // bisections of one piece; 2^-60 is below double precision
constexpr std::size_t kMaxPointsPerSegment = 10'000'000;

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
Vec2 lerp(Vec2 a, Vec2 b, double t) { return a + t * (b - a); }

// Roots of a t^2 + b t + c strictly inside (0, 1); returns how many.
int unit_roots(double a, double b, double c, double* roots) {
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
void subcurve(const Vec2* p, double a, double b, Vec2 a_end, Vec2 b_end, Vec2* out) {
    const Vec2 q0 = lerp(p[0], p[1], a), q1 = lerp(p[1], p[2], a), q2 = lerp(p[2], p[3], a);
    const Vec2 r0 = lerp(q0, q1, a), r1 = lerp(q1, q2, a);  // f(a, a, .)
    const Vec2 s0 = lerp(q0, q1, b), s1 = lerp(q1, q2, b);  // f(a, b, .)
    out[0] = a_end;
    out[1] = lerp(r0, r1, b);  // f(a, a, b)
    out[2] = lerp(s0, s1, b);  // f(a, b, b)
    out[3] = b_end;
}

// sqrt(curvature) * speed = sqrt(|B' x B''| / |B'|), the density of optimal points.
double point_density(const Vec2* p, double t) {
    const double u = 1.0 - t;
    const Vec2 d1 = 3.0 * (u * u * (p[1] - p[0]) + 2.0 * u * t * (p[2] - p[1]) +
                           t * t * (p[3] - p[2]));
    const Vec2 d2 = 6.0 * (u * (p[2] - 2.0 * p[1] + p[0]) + t * (p[3] - 2.0 * p[2] + p[1]));
    const double speed = glm::length(d1);
    if (!(speed > 0.0)) return 0.0;
    return std::sqrt(std::fabs(cross(d1, d2)) / speed);
}

}  // namespace

Vec2 cubic_point(const Vec2* p, double t) {
    const Vec2 q0 = lerp(p[0], p[1], t), q1 = lerp(p[1], p[2], t), q2 = lerp(p[2], p[3], t);
    return lerp(lerp(q0, q1, t), lerp(q1, q2, t), t);
}

double chord_distance_bound(const Vec2* p) {
    const Vec2 c = p[3] - p[0];
    const double len = glm::length(c);
    const double extent = std::max({glm::length(p[1] - p[0]), glm::length(p[2] - p[0]), len});
    if (!(len > 1e-12 * extent)) return extent;  // a point-like chord: the hull bound
    const Vec2 u = c / len, nrm(-u.y, u.x);
    // Signed distance from the line: h(t) = 3 (1-t)^2 t d1 + 3 (1-t) t^2 d2, h(0) = h(1) = 0.
    const double d1 = glm::dot(nrm, p[1] - p[0]), d2 = glm::dot(nrm, p[2] - p[0]);
    double h_max = 0.0, roots[2];
    const int nh = unit_roots(3.0 * (d1 - d2), 2.0 * d2 - 4.0 * d1, d1, roots);
    for (int k = 0; k < nh; ++k) {
        const double t = roots[k], w = 1.0 - t;
        h_max = std::max(h_max, std::fabs(3.0 * w * t * (w * d1 + t * d2)));
    }
    // Position along the chord: the cubic with coefficients 0, e1, e2, len. It stays in
    // [0, len] when e1 and e2 do (convex hull); otherwise find how far it overshoots.
    const double e1 = glm::dot(u, p[1] - p[0]), e2 = glm::dot(u, p[2] - p[0]);
    double over = 0.0;
    if (e1 < 0.0 || e1 > len || e2 < 0.0 || e2 > len) {
        const double a0 = e1, a1 = e2 - e1, a2 = len - e2;  // derivative / 3, Bernstein form
        const int ng = unit_roots(a0 - 2.0 * a1 + a2, 2.0 * (a1 - a0), a0, roots);
        for (int k = 0; k < ng; ++k) {
            const double t = roots[k], w = 1.0 - t;
            const double g = 3.0 * w * w * t * e1 + 3.0 * w * t * t * e2 + t * t * t * len;
            over = std::max({over, -g, g - len});
        }
    }
    return std::sqrt(h_max * h_max + over * over);
}

Flattening flatten_cubics(const Vec2* ctrl, std::size_t segments, double tol) {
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
    out.points.reserve(segments * 8);
    out.segment.reserve(segments * 8);
    out.t.reserve(segments * 8);
    const auto emit = [&](const Vec2* p, std::size_t s, double t, Vec2 point) {
        (void)p;
        out.points.push_back(point);
        out.segment.push_back(static_cast<std::int64_t>(s));
        out.t.push_back(t);
    };

    std::size_t path_start = 0;
    std::vector<double> cuts;  // placed parameters of one segment, 0 ... 1
    struct Piece {
        double a, b;
        Vec2 pa, pb;
        int depth;
    };
    std::vector<Piece> stack;
    for (std::size_t s = 0; s < segments; ++s) {
        const Vec2* p = ctrl + 4 * s;
        const bool continues = s + 1 < segments && ctrl[4 * (s + 1)] == p[3];
        if (s > 0 && ctrl[4 * s] != ctrl[4 * s - 1]) path_start = s;
        const bool closes = !continues && p[3] == ctrl[4 * path_start];

        // Curvature placement.
        cuts.clear();
        cuts.push_back(0.0);
        if (chord_distance_bound(p) > tol) {
            double cumulative[kSamples + 1];
            cumulative[0] = 0.0;
            double prev = point_density(p, 0.0);
            for (int k = 1; k <= kSamples; ++k) {
                const double next = point_density(p, double(k) / kSamples);
                cumulative[k] = cumulative[k - 1] + 0.5 * (prev + next) / kSamples;
                prev = next;
            }
            const double total = cumulative[kSamples];
            const double wanted = total / std::sqrt(8.0 * kPlacementShare * tol);
            if (std::isfinite(wanted) && wanted > 1.0) {
                if (wanted > double(kMaxPointsPerSegment))
                    fail("tol", "segment " + std::to_string(s) + " would need over " +
                                    std::to_string(kMaxPointsPerSegment) +
                                    " points at tolerance " + std::to_string(tol));
                const auto pieces = static_cast<std::size_t>(std::ceil(wanted));
                int k = 0;
                for (std::size_t q = 1; q < pieces; ++q) {
                    const double target = total * double(q) / double(pieces);
                    while (k < kSamples - 1 && cumulative[k + 1] < target) ++k;
                    const double span = cumulative[k + 1] - cumulative[k];
                    const double frac = span > 0.0 ? (target - cumulative[k]) / span : 0.0;
                    const double t = (k + std::clamp(frac, 0.0, 1.0)) / kSamples;
                    if (t > cuts.back() && t < 1.0) cuts.push_back(t);
                }
            }
        }
        cuts.push_back(1.0);

        // Certification, bisecting pieces that fail, left to right.
        Vec2 pa = p[0];
        for (std::size_t q = 0; q + 1 < cuts.size(); ++q) {
            const double b = cuts[q + 1];
            const Vec2 pb = b == 1.0 ? p[3] : cubic_point(p, b);
            stack.push_back({cuts[q], b, pa, pb, 0});
            while (!stack.empty()) {
                const Piece piece = stack.back();
                stack.pop_back();
                Vec2 sub[4];
                subcurve(p, piece.a, piece.b, piece.pa, piece.pb, sub);
                if (chord_distance_bound(sub) <= tol) {
                    emit(p, s, piece.a, piece.pa);
                    continue;
                }
                if (piece.depth >= kMaxDepth)
                    fail("tol", "segment " + std::to_string(s) + " could not be flattened to " +
                                    std::to_string(tol) + " within double precision");
                const double mid = 0.5 * (piece.a + piece.b);
                const Vec2 pm = cubic_point(p, mid);
                stack.push_back({mid, piece.b, pm, piece.pb, piece.depth + 1});
                stack.push_back({piece.a, mid, piece.pa, pm, piece.depth + 1});
            }
            pa = pb;
        }
        if (!continues && !closes) emit(p, s, 1.0, p[3]);
    }
    return out;
}

}  // namespace lianpu
