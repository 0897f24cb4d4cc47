#include "lianpu/cubic_fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"
#include "lianpu/simd.hpp"

namespace lianpu {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Refits of a piece (each after a Newton step on its parameters) before it is given up, and
// of one with a free handle; from the second refit on, a piece that misses by more than
// kReparamReach * tol without halving its miss in the last refit is given up at once.
constexpr int kRefits = 3;
constexpr int kCornerRefits = 4;
constexpr double kReparamReach = 2.0;
// The first segment of a run tries this many vertices; later ones start from the reach of
// the one before.
constexpr std::size_t kFirstReach = 16;
// Points this close to the chord (relative to the coordinates' size) are collinear.
constexpr double kCollinear = 1e-9;

LIANPU_INLINE double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

LIANPU_INLINE Vec2 unit(Vec2 v) {
    const double len = glm::length(v);
    return len > 0.0 ? v / len : Vec2(0.0);
}

// A cubic in the power basis, a0 + a1 t + a2 t^2 + a3 t^3: the curve and its derivatives
// by Horner's rule, a third of the Bernstein form's multiplications where the same cubic is
// evaluated at every point of a piece.
struct Poly {
    Vec2 a0{0.0}, a1{0.0}, a2{0.0}, a3{0.0};
    Poly() = default;
    LIANPU_INLINE explicit Poly(const Vec2* c)
        : a0(c[0]),
          a1(3.0 * (c[1] - c[0])),
          a2(3.0 * (c[2] - 2.0 * c[1] + c[0])),
          a3(c[3] - c[0] + 3.0 * (c[1] - c[2])) {}
    LIANPU_INLINE Vec2 at(double t) const { return ((a3 * t + a2) * t + a1) * t + a0; }
    LIANPU_INLINE Vec2 d1(double t) const { return (3.0 * a3 * t + 2.0 * a2) * t + a1; }
    LIANPU_INLINE Vec2 d2(double t) const { return 6.0 * a3 * t + 2.0 * a2; }
};

// The squared distance from p to the segment a b where it is above floor2; floor2 itself
// where it is not (the perpendicular case then needs no division).
LIANPU_INLINE double segment_distance2_above(Vec2 p, Vec2 a, Vec2 b, double floor2) {
    const Vec2 ab = b - a, ap = p - a;
    const double len2 = glm::dot(ab, ab), along = glm::dot(ap, ab);
    if (!(along > 0.0 && len2 > 0.0)) return std::max(floor2, glm::dot(ap, ap));
    if (along >= len2) {
        const Vec2 bp = p - b;
        return std::max(floor2, glm::dot(bp, bp));
    }
    const double across = cross(ap, ab);
    return across * across > floor2 * len2 ? across * across / len2 : floor2;
}

// Bessel's tangent at `here`: the derivative of the parabola through the three points with
// chord-length nodes, which is exact for points on a parabola and weights the shorter
// (nearer) edge more.
LIANPU_INLINE Vec2 smooth_tangent(Vec2 prev, Vec2 here, Vec2 next) {
    const Vec2 a = here - prev, b = next - here;
    const double la = glm::length(a), lb = glm::length(b);
    return unit((lb / (la + lb)) * (a / la) + (la / (la + lb)) * (b / lb));
}

// The direction leaving q0 along q0, q1, q2 (q2 may be absent): the one-sided derivative
// of the parabola through them at q0, with chord-length nodes 0, h1, h1 + h2.
LIANPU_INLINE Vec2 end_tangent(Vec2 q0, Vec2 q1, const Vec2* q2) {
    const Vec2 chord = unit(q1 - q0);
    if (q2 == nullptr) return chord;
    const double h1 = glm::length(q1 - q0), h2 = glm::length(*q2 - q1);
    const Vec2 d = -(2.0 * h1 + h2) / (h1 * (h1 + h2)) * q0 + (h1 + h2) / (h1 * h2) * q1 -
                   h1 / (h2 * (h1 + h2)) * *q2;
    const Vec2 t = unit(d);
    return glm::dot(t, chord) > 0.0 ? t : chord;  // a hairpin: the first edge is the safer guess
}

// The straight cubic from p to q, its handles where an SVG L command puts them.
LIANPU_INLINE void push_line_into(Vec2* c, Vec2 p, Vec2 q) {
    const Vec2 d = q - p;
    c[0] = p, c[1] = p + d / 3.0, c[2] = q - d / 3.0, c[3] = q;
}

void push_line(std::vector<Vec2>& out, Vec2 p, Vec2 q) {
    Vec2 c[4];
    push_line_into(c, p, q);
    out.insert(out.end(), c, c + 4);
}

// Solves the k x k system M z = x (k <= 4) by Gaussian elimination with partial pivoting;
// false when it is singular (a pivot below 1e-12 of the largest diagonal entry).
LIANPU_INLINE bool solve(double (&M)[4][4], double (&x)[4], int k) {
    double scale = 0.0;
    for (int i = 0; i < k; ++i) scale = std::max(scale, std::fabs(M[i][i]));
    for (int col = 0; col < k; ++col) {
        int pivot = col;
        for (int r = col + 1; r < k; ++r)
            if (std::fabs(M[r][col]) > std::fabs(M[pivot][col])) pivot = r;
        if (!(std::fabs(M[pivot][col]) > 1e-12 * scale)) return false;
        std::swap(M[pivot], M[col]);
        std::swap(x[pivot], x[col]);
        for (int r = col + 1; r < k; ++r) {
            const double f = M[r][col] / M[col][col];
            for (int j = col; j < k; ++j) M[r][j] -= f * M[col][j];
            x[r] -= f * x[col];
        }
    }
    for (int col = k - 1; col >= 0; --col) {
        for (int j = col + 1; j < k; ++j) x[col] -= M[col][j] * x[j];
        x[col] /= M[col][col];
    }
    return true;
}

// The handles of the cubic from q[0] to q[n-1], by least squares at the parameters u:
// each a length along its fixed unit tangent (ta leaving q[0], tb leaving q[n-1]
// backwards), or, at a corner (free_a, free_b), a free vector. Without `previous`, of the
// point distances (Schneider 1990); with it, of the distances along the normals of the
// previous cubic at u (tangent distance minimisation, Wang, Pottmann & Liu 2006), which
// ignores the slip of the parameters along the curve and so converges in a step or two
// where Schneider's alternation creeps. Returns false, leaving c alone, when the system is
// singular or a handle is degenerate (a tangent's length turned backwards or zero).
template <bool FreeA, bool FreeB, bool Normal>
LIANPU_INLINE bool fit_handles_of(const Vec2* q, const double* u, std::size_t n, Vec2 ta, Vec2 tb,
                                  const Vec2* previous, Vec2* c) {
    constexpr int k = (FreeA ? 2 : 1) + (FreeB ? 2 : 1);
    const Vec2 p0 = q[0], p3 = q[n - 1];
    // The previous cubic (when Normal), whose normals weigh the gaps.
    Poly prev;
    if constexpr (Normal) prev = Poly(previous);
    double M[4][4] = {}, x[4] = {};
    for (std::size_t i = 0; i < n; ++i) {
        const double t = u[i], s = 1.0 - t;
        const double b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
        Vec2 cols[k];  // the curve point's derivative by each unknown
        int j = 0;
        if constexpr (FreeA) {
            cols[j++] = Vec2(b1, 0.0), cols[j++] = Vec2(0.0, b1);
        } else {
            cols[j++] = b1 * ta;
        }
        if constexpr (FreeB) {
            cols[j++] = Vec2(b2, 0.0), cols[j++] = Vec2(0.0, b2);
        } else {
            cols[j++] = b2 * tb;
        }
        const Vec2 rest = q[i] - ((b0 + b1) * p0 + (b2 + b3) * p3);
        if constexpr (Normal) {
            // Distances along the unit normal n = m / |m|: each product of two of them
            // carries 1 / |m|^2, so no square root is needed.
            const Vec2 d = prev.d1(t);
            const Vec2 m(-d.y, d.x);
            const double mm = glm::dot(m, m);
            if (!(mm > 0.0)) continue;  // a cusp: no normal, no weight
            const double w = 1.0 / mm;
            double row[k];
            for (int a = 0; a < k; ++a) row[a] = glm::dot(cols[a], m);
            const double r = w * glm::dot(rest, m);
            for (int a = 0; a < k; ++a) {
                for (int b = a; b < k; ++b) M[a][b] += w * row[a] * row[b];
                x[a] += row[a] * r;
            }
        } else {
            for (int a = 0; a < k; ++a) {
                for (int b = a; b < k; ++b) M[a][b] += glm::dot(cols[a], cols[b]);
                x[a] += glm::dot(cols[a], rest);
            }
        }
    }
    for (int a = 0; a < k; ++a)
        for (int b = 0; b < a; ++b) M[a][b] = M[b][a];
    if (!solve(M, x, k)) return false;
    Vec2 h1, h2;
    constexpr int second = FreeA ? 2 : 1;
    if constexpr (FreeA)
        h1 = Vec2(x[0], x[1]);
    else
        h1 = x[0] * ta;
    if constexpr (FreeB)
        h2 = Vec2(x[second], x[second + 1]);
    else
        h2 = x[second] * tb;
    const double eps = 1e-6 * glm::length(p3 - p0);
    const auto good = [eps](bool free, double along, Vec2 h) {
        return free ? glm::length(h) > eps : along > eps;
    };
    if (!good(FreeA, x[0], h1) || !good(FreeB, x[second], h2)) return false;
    c[0] = p0;
    c[1] = p0 + h1;
    c[2] = p3 + h2;
    c[3] = p3;
    return true;
}

LIANPU_INLINE bool fit_handles(const Vec2* q, const double* u, std::size_t n, Vec2 ta, Vec2 tb,
                               bool free_a, bool free_b, const Vec2* previous, Vec2* c) {
    // fit_handles_of, one instance per case of free handles and weights, so that the k x k
    // sums unroll.
    const bool normal = previous != nullptr;
    if (free_a && free_b)
        return normal ? fit_handles_of<true, true, true>(q, u, n, ta, tb, previous, c)
                      : fit_handles_of<true, true, false>(q, u, n, ta, tb, previous, c);
    if (free_a)
        return normal ? fit_handles_of<true, false, true>(q, u, n, ta, tb, previous, c)
                      : fit_handles_of<true, false, false>(q, u, n, ta, tb, previous, c);
    if (free_b)
        return normal ? fit_handles_of<false, true, true>(q, u, n, ta, tb, previous, c)
                      : fit_handles_of<false, true, false>(q, u, n, ta, tb, previous, c);
    return normal ? fit_handles_of<false, false, true>(q, u, n, ta, tb, previous, c)
                  : fit_handles_of<false, false, false>(q, u, n, ta, tb, previous, c);
}

// Schneider's fallback when least squares fails: handles a third of the chord long (of the
// length, for a run that closes on itself).
LIANPU_INLINE void third_handles(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb, double length,
                                 Vec2* c) {
    const double chord = glm::length(q[n - 1] - q[0]);
    const double h = (chord > 1e-6 * length ? chord : length) / 3.0;
    c[0] = q[0];
    c[1] = q[0] + h * ta;
    c[2] = q[n - 1] + h * tb;
    c[3] = q[n - 1];
}

// Newton's step towards the closest curve point, for the inner parameters.
LIANPU_INLINE void reparametrise(const Vec2* c, const Vec2* q, double* u, std::size_t n) {
    const Poly p(c);
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const Vec2 d = p.at(u[i]) - q[i], d1 = p.d1(u[i]), d2 = p.d2(u[i]);
        const double den = glm::dot(d1, d1) + glm::dot(d, d2);
        if (den > 0.0) u[i] = std::clamp(u[i] - glm::dot(d, d1) / den, 0.0, 1.0);
    }
}

// fit_error, inlined into the clones of fit_cubics.
LIANPU_INLINE double measure(const Vec2* c, const Vec2* q, const double* u, std::size_t n,
                             std::size_t* worst, double give_up) {
    // Squared distances throughout; an edge's neighbours are looked at only when the edge
    // itself is further than the worst gap so far (they can only lower its distance).
    const double limit2 = give_up * give_up;
    double err2 = 0.0, prev_gap2 = 0.0;
    *worst = 0;
    const Poly p(c);
    for (std::size_t i = 0; i < n; ++i) {
        const Vec2 g = p.at(u[i]) - q[i];
        const double gap2 = glm::dot(g, g);
        if (gap2 > err2) err2 = gap2, *worst = i;
        if (i > 0) {  // edge i-1 .. i
            const Vec2 mid = p.at(0.5 * (u[i - 1] + u[i]));
            double d2 = segment_distance2_above(mid, q[i - 1], q[i], err2);
            if (d2 > err2 && i >= 2)
                d2 = std::min(d2, segment_distance2_above(mid, q[i - 2], q[i - 1], err2));
            if (d2 > err2 && i + 1 < n)
                d2 = std::min(d2, segment_distance2_above(mid, q[i], q[i + 1], err2));
            if (d2 > err2) err2 = d2, *worst = prev_gap2 > gap2 ? i - 1 : i;
        }
        if (err2 > limit2) break;
        prev_gap2 = gap2;
    }
    return std::sqrt(err2);
}

class RunFitter {
  public:
    RunFitter(double tol, std::vector<Vec2>& out) : tol_(tol), out_(out) {}

    // Fits q[0..n-1] (n >= 2) leaving q[0] along ta and q[n-1] (backwards) along tb, greedily:
    // each segment reaches as far along as a cubic within tol can (found by growing from
    // the previous segment's reach, then bisection), which keeps the count near the least.
    // A run that starts (ends) at a corner has free handles there.
    LIANPU_INLINE void fit(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb, bool corners) {
        if (u_.size() < n) u_.resize(n);
        std::size_t a = 0, reach = kFirstReach;
        Vec2 leaving = ta, best[4], c[4];
        const auto attempt = [&](std::size_t b) {
            const Vec2 back = b == n - 1 ? tb : -smooth_tangent(q[b - 1], q[b], q[b + 1]);
            if (!fit_piece(q + a, b - a + 1, leaving, back, corners && a == 0,
                           corners && b == n - 1, c))
                return false;
            std::copy(c, c + 4, best);
            return true;
        };
        while (a + 1 < n) {
            // The last b known to fit (a two-point piece is a line, which always does) and
            // the first known not to.
            std::size_t fits = a + 1, misses = n;
            push_line_into(best, q[a], q[a + 1]);
            // Grow by half the reach at a time until a fit fails.
            for (std::size_t b = std::min(a + reach, n - 1); b > fits;
                 b = std::min(a + (3 * (b - a) + 1) / 2, n - 1)) {
                if (!attempt(b)) {
                    misses = b;
                    break;
                }
                fits = b;
                if (b == n - 1) break;
            }
            // Bisection, to within a quarter of the reach: the last few vertices cost
            // more fits than the segments they would save.
            while (misses - fits > std::max<std::size_t>(1, (fits - a) / 4)) {
                const std::size_t mid = fits + (misses - fits) / 2;
                if (attempt(mid))
                    fits = mid;
                else
                    misses = mid;
            }
            out_.insert(out_.end(), best, best + 4);
            reach = fits - a;
            a = fits;
            if (a + 1 < n) leaving = smooth_tangent(q[a - 1], q[a], q[a + 1]);
        }
    }

  private:
    // Whether one cubic `out` fits q[0..n-1] (n >= 2) within tol, leaving along ta and tb
    // (or, at a corner, with a free handle there: ta or tb is then only the first guess).
    LIANPU_INLINE bool fit_piece(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb, bool free_a,
                                 bool free_b, Vec2* out) {
        if (n == 2) {
            push_line_into(out, q[0], q[1]);
            return true;
        }
        double* u = u_.data();
        u[0] = 0.0;
        double scale = 1.0;
        for (std::size_t i = 1; i < n; ++i) {
            u[i] = u[i - 1] + glm::length(q[i] - q[i - 1]);
            scale = std::max({scale, std::fabs(q[i].x), std::fabs(q[i].y)});
        }
        const double length = u[n - 1];
        for (std::size_t i = 1; i < n; ++i) u[i] /= length;
        if (collinear(q, n, scale)) {
            push_line_into(out, q[0], q[n - 1]);
            return true;
        }
        Vec2* c = out;
        Vec2 next[4];
        std::size_t worst = 0;  // unused: a run is cut where the longest fitting piece ends
        if (!fit_handles(q, u, n, ta, tb, free_a, free_b, nullptr, c))
            third_handles(q, n, ta, tb, length, c);
        double err = 0.0;
        // A piece with a free handle (at a corner) converges more slowly: more refits.
        const int refits = free_a || free_b ? kCornerRefits : kRefits;
        double before = INFINITY;
        for (int step = 0;; ++step) {
            reparametrise(c, q, u, n);  // gaps measured from (nearly) the closest points
            // From the second refit on, a fit more than kReparamReach * tol off that did not
            // at least halve its gap in the last refit is given up, so the measure may stop
            // as soon as it sees that much (the first fits' parameters are too far from the
            // closest points to judge by).
            const double give_up = step == refits ? tol_
                                   : step >= 2    ? std::max(kReparamReach * tol_, 0.5 * before)
                                                  : INFINITY;
            err = measure(c, q, u, n, &worst, give_up);
            if (err <= tol_) break;
            if (err > give_up || step == refits) return false;
            if (!fit_handles(q, u, n, ta, tb, free_a, free_b, c, next)) return false;
            std::copy(next, next + 4, c);
            before = err;
        }
        return err <= tol_;
    }

    // All points on the chord, in order along it (a straight edge of the art).
    LIANPU_INLINE static bool collinear(const Vec2* q, std::size_t n, double scale) {
        const Vec2 chord = q[n - 1] - q[0];
        const double len = glm::length(chord);
        if (!(len > kCollinear * scale)) return false;
        double along = 0.0;
        for (std::size_t i = 1; i < n; ++i) {
            const Vec2 d = q[i] - q[0];
            if (std::fabs(cross(chord, d)) > kCollinear * scale * len) return false;
            const double s = glm::dot(chord, d);
            if (s < along) return false;
            along = s;
        }
        return true;
    }

    double tol_;
    std::vector<Vec2>& out_;
    std::vector<double> u_;  // parameters of the piece being fitted
};

}  // namespace

double fit_error(const Vec2* c, const Vec2* q, const double* u, std::size_t n, std::size_t* worst,
                 double give_up) {
    return measure(c, q, u, n, worst, give_up);
}

LIANPU_HOT CubicFit fit_cubics(const Vec2* points, std::size_t count,
                               const std::int64_t* ring_offsets, std::size_t rings, double tol,
                               double corner_angle) {
    if (!(std::isfinite(tol) && tol > 0.0))
        fail("tol", "expected a finite number > 0 (canvas units), got " + repr(tol));
    if (!(corner_angle > 0.0 && corner_angle <= 180.0))
        fail("corner_angle", "expected degrees in (0, 180], got " + repr(corner_angle));
    if (rings == 0 || ring_offsets[0] != 0 || ring_offsets[rings] != std::int64_t(count))
        fail("ring_offsets", "expected offsets from 0 to the point count " + std::to_string(count) +
                                 ", one more than the rings");
    for (std::size_t r = 0; r < rings; ++r)
        if (ring_offsets[r + 1] <= ring_offsets[r])
            fail("ring_offsets", "ring " + std::to_string(r) + " is empty or reversed (offsets " +
                                     std::to_string(ring_offsets[r]) + ", " +
                                     std::to_string(ring_offsets[r + 1]) +
                                     "): expected at least one point per ring");
    if (!all_finite(&points[0].x, 2 * count)) {
        std::size_t i = 0;
        while (std::isfinite(points[i].x) && std::isfinite(points[i].y)) ++i;
        fail("points", "expected finite coordinates, got (" + repr(points[i].x) + ", " +
                           repr(points[i].y) + ") in row " + std::to_string(i));
    }
    const double corner_cos = std::cos(corner_angle * kPi / 180.0);
    CubicFit f;
    f.ring_starts.reserve(rings + 1);
    f.ring_starts.push_back(0);
    RunFitter fitter(tol, f.ctrl);
    std::vector<Vec2> ring;
    std::vector<std::size_t> corners;
    for (std::size_t r = 0; r < rings; ++r) {
        // The ring without repeated points, and without a closing copy of its first.
        ring.clear();
        for (auto i = ring_offsets[r]; i < ring_offsets[r + 1]; ++i)
            if (ring.empty() || points[i] != ring.back()) ring.push_back(points[i]);
        while (ring.size() > 1 && ring.back() == ring.front()) ring.pop_back();
        const std::size_t n = ring.size();
        if (n == 1) {
            f.ctrl.insert(f.ctrl.end(), 4, ring[0]);
        } else if (n == 2) {
            push_line(f.ctrl, ring[0], ring[1]);
            push_line(f.ctrl, ring[1], ring[0]);
        } else {
            corners.clear();
            for (std::size_t i = 0; i < n; ++i) {
                const Vec2 a = ring[i] - ring[(i + n - 1) % n], b = ring[(i + 1) % n] - ring[i];
                if (glm::dot(a, b) < corner_cos * glm::length(a) * glm::length(b))
                    corners.push_back(i);
            }
            // Start at the first corner (or at vertex 0, a smooth join, when there is none)
            // and repeat the start at the end: every run is then a contiguous stretch.
            const std::size_t start = corners.empty() ? 0 : corners[0];
            std::rotate(ring.begin(), ring.begin() + std::ptrdiff_t(start), ring.end());
            ring.push_back(ring[0]);
            for (auto& c : corners) c -= start;
            corners.push_back(n);
            if (corners.size() == 1) {  // no corner: one run around, G1 at vertex 0
                const Vec2 t = smooth_tangent(ring[n - 1], ring[0], ring[1]);
                fitter.fit(ring.data(), n + 1, t, -t, false);
            } else {
                for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
                    const std::size_t a = corners[k], b = corners[k + 1], m = b - a + 1;
                    const Vec2* q = ring.data() + a;
                    const Vec2 ta = end_tangent(q[0], q[1], m > 2 ? &q[2] : nullptr);
                    const Vec2 tb = end_tangent(q[m - 1], q[m - 2], m > 2 ? &q[m - 3] : nullptr);
                    fitter.fit(q, m, ta, tb, true);
                }
            }
        }
        f.ring_starts.push_back(std::int64_t(f.ctrl.size() / 4));
    }
    return f;
}

}  // namespace lianpu
