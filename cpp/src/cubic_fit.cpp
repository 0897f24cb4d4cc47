#include "lianpu/cubic_fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"

namespace lianpu {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Refits of a run (each after a Newton step on its parameters) before it is split; a run
// that misses by more than kReparamReach * tol after its first refit is split at once.
constexpr int kRefits = 3;
constexpr double kReparamReach = 2.0;
// Points this close to the chord (relative to the coordinates' size) are collinear.
constexpr double kCollinear = 1e-9;

double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }

Vec2 unit(Vec2 v) {
    const double len = glm::length(v);
    return len > 0.0 ? v / len : Vec2(0.0);
}

Vec2 bezier(const Vec2* c, double t) {
    const double s = 1.0 - t;
    return s * s * s * c[0] + 3.0 * s * s * t * c[1] + 3.0 * s * t * t * c[2] + t * t * t * c[3];
}

Vec2 bezier_d1(const Vec2* c, double t) {
    const double s = 1.0 - t;
    return 3.0 * (s * s * (c[1] - c[0]) + 2.0 * s * t * (c[2] - c[1]) + t * t * (c[3] - c[2]));
}

Vec2 bezier_d2(const Vec2* c, double t) {
    return 6.0 * ((1.0 - t) * (c[2] - 2.0 * c[1] + c[0]) + t * (c[3] - 2.0 * c[2] + c[1]));
}

double segment_distance(Vec2 p, Vec2 a, Vec2 b) {
    const Vec2 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0.0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * ab));
}

// Bessel's tangent at `here`: the derivative of the parabola through the three points with
// chord-length nodes, which is exact for points on a parabola and weights the shorter
// (nearer) edge more.
Vec2 smooth_tangent(Vec2 prev, Vec2 here, Vec2 next) {
    const Vec2 a = here - prev, b = next - here;
    const double la = glm::length(a), lb = glm::length(b);
    return unit((lb / (la + lb)) * (a / la) + (la / (la + lb)) * (b / lb));
}

// The direction leaving q0 along q0, q1, q2 (q2 may be absent): the one-sided derivative
// of the parabola through them at q0, with chord-length nodes 0, h1, h1 + h2.
Vec2 end_tangent(Vec2 q0, Vec2 q1, const Vec2* q2) {
    const Vec2 chord = unit(q1 - q0);
    if (q2 == nullptr) return chord;
    const double h1 = glm::length(q1 - q0), h2 = glm::length(*q2 - q1);
    const Vec2 d = -(2.0 * h1 + h2) / (h1 * (h1 + h2)) * q0 + (h1 + h2) / (h1 * h2) * q1 -
                   h1 / (h2 * (h1 + h2)) * *q2;
    const Vec2 t = unit(d);
    return glm::dot(t, chord) > 0.0 ? t : chord;  // a hairpin: the first edge is the safer guess
}

void push_line(std::vector<Vec2>& out, Vec2 p, Vec2 q) {
    const Vec2 d = q - p;
    out.insert(out.end(), {p, p + d / 3.0, q - d / 3.0, q});  // as an SVG L command reads
}

// The handle lengths of the cubic from q[0] to q[n-1] whose handles leave along ta and tb,
// by least squares at the parameters u. Without `previous`, of the point distances
// (Schneider 1990); with it, of the distances along the normals of the previous cubic at u
// (tangent distance minimisation, Wang, Pottmann & Liu 2006), which ignores the slip of the
// parameters along the curve and so converges in a step or two where Schneider's
// alternation creeps. Returns false, leaving c alone, when the system is singular or a
// handle turns backwards.
bool fit_handles(const Vec2* q, const double* u, std::size_t n, Vec2 ta, Vec2 tb,
                 const Vec2* previous, Vec2* c) {
    const Vec2 p0 = q[0], p3 = q[n - 1];
    double c11 = 0, c12 = 0, c22 = 0, x1 = 0, x2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double t = u[i], s = 1.0 - t;
        const double b0 = s * s * s, b1 = 3 * s * s * t, b2 = 3 * s * t * t, b3 = t * t * t;
        const Vec2 a1 = b1 * ta, a2 = b2 * tb;
        const Vec2 rest = q[i] - ((b0 + b1) * p0 + (b2 + b3) * p3);
        if (previous != nullptr) {
            const Vec2 d = bezier_d1(previous, t);
            const Vec2 normal = unit(Vec2(-d.y, d.x));
            const double n1 = glm::dot(a1, normal), n2 = glm::dot(a2, normal);
            const double r = glm::dot(rest, normal);
            c11 += n1 * n1, c12 += n1 * n2, c22 += n2 * n2, x1 += n1 * r, x2 += n2 * r;
        } else {
            c11 += glm::dot(a1, a1), c12 += glm::dot(a1, a2), c22 += glm::dot(a2, a2);
            x1 += glm::dot(a1, rest), x2 += glm::dot(a2, rest);
        }
    }
    const double det = c11 * c22 - c12 * c12;
    if (!(std::fabs(det) > 1e-12 * c11 * c22)) return false;
    const double alpha1 = (x1 * c22 - x2 * c12) / det, alpha2 = (c11 * x2 - c12 * x1) / det;
    const double eps = 1e-6 * glm::length(p3 - p0);
    if (!(alpha1 > eps && alpha2 > eps)) return false;
    c[0] = p0;
    c[1] = p0 + alpha1 * ta;
    c[2] = p3 + alpha2 * tb;
    c[3] = p3;
    return true;
}

// Schneider's fallback when least squares fails: handles a third of the chord long (of the
// length, for a run that closes on itself).
void third_handles(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb, double length, Vec2* c) {
    const double chord = glm::length(q[n - 1] - q[0]);
    const double h = (chord > 1e-6 * length ? chord : length) / 3.0;
    c[0] = q[0];
    c[1] = q[0] + h * ta;
    c[2] = q[n - 1] + h * tb;
    c[3] = q[n - 1];
}

// Newton's step towards the closest curve point, for the inner parameters.
void reparametrise(const Vec2* c, const Vec2* q, double* u, std::size_t n) {
    for (std::size_t i = 1; i + 1 < n; ++i) {
        const Vec2 d = bezier(c, u[i]) - q[i], d1 = bezier_d1(c, u[i]), d2 = bezier_d2(c, u[i]);
        const double den = glm::dot(d1, d1) + glm::dot(d, d2);
        if (den > 0.0) u[i] = std::clamp(u[i] - glm::dot(d, d1) / den, 0.0, 1.0);
    }
}

class RunFitter {
  public:
    RunFitter(double tol, std::vector<Vec2>& out) : tol_(tol), out_(out) {}

    // A stretch q[a..b] still to fit, leaving q[a] along ta and q[b] backwards along tb.
    struct Piece {
        std::size_t a, b;
        Vec2 ta, tb;
    };

    // Fits q[0..n-1] (n >= 2) leaving q[0] along ta and q[n-1] (backwards) along tb.
    void fit(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb) {
        if (u_.size() < n) u_.resize(n);
        std::vector<Piece>& stack = stack_;
        stack.assign(1, Piece{0, n - 1, ta, tb});
        while (!stack.empty()) {
            const Piece p = stack.back();
            stack.pop_back();
            std::size_t worst = 0;
            if (fit_piece(q + p.a, p.b - p.a + 1, p.ta, p.tb, &worst)) continue;
            const std::size_t k = std::clamp(p.a + worst, p.a + 1, p.b - 1);
            const Vec2 t = smooth_tangent(q[k - 1], q[k], q[k + 1]);
            stack.push_back(Piece{k, p.b, t, p.tb});  // popped second: output stays in order
            stack.push_back(Piece{p.a, k, p.ta, -t});
        }
    }

  private:
    // Appends a cubic through q[0..n-1] and returns true, or returns false with the index of
    // the worst vertex to split at.
    bool fit_piece(const Vec2* q, std::size_t n, Vec2 ta, Vec2 tb, std::size_t* worst) {
        if (n == 2) {
            push_line(out_, q[0], q[1]);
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
            push_line(out_, q[0], q[n - 1]);
            return true;
        }
        Vec2 c[4], next[4];
        if (!fit_handles(q, u, n, ta, tb, nullptr, c)) third_handles(q, n, ta, tb, length, c);
        double err = 0.0;
        for (int step = 0;; ++step) {
            reparametrise(c, q, u, n);  // gaps measured from (nearly) the closest points
            err = fit_error(c, q, u, n, worst);
            if (err <= tol_ || step == kRefits) break;
            if (step >= 1 && err > kReparamReach * tol_) {
                // Far off: halve by length. The worst vertex of a poor fit tends to lie near
                // an end, and splitting there peels off short pieces one after another.
                *worst = std::size_t(std::lower_bound(u, u + n, 0.5) - u);
                return false;
            }
            if (!fit_handles(q, u, n, ta, tb, c, next)) break;
            std::copy(next, next + 4, c);
        }
        if (err > tol_) return false;
        out_.insert(out_.end(), c, c + 4);
        return true;
    }

    // All points on the chord, in order along it (a straight edge of the art).
    static bool collinear(const Vec2* q, std::size_t n, double scale) {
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
    std::vector<double> u_;       // parameters of the piece being fitted
    std::vector<Piece> stack_;    // pieces still to fit, the next one last
};

}  // namespace

double fit_error(const Vec2* c, const Vec2* q, const double* u, std::size_t n, std::size_t* worst) {
    double err = 0.0, prev_gap = 0.0;
    *worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double gap = glm::length(bezier(c, u[i]) - q[i]);
        if (gap > err) err = gap, *worst = i;
        if (i > 0) {  // edge i-1 .. i
            const Vec2 mid = bezier(c, 0.5 * (u[i - 1] + u[i]));
            double d = segment_distance(mid, q[i - 1], q[i]);
            if (i >= 2) d = std::min(d, segment_distance(mid, q[i - 2], q[i - 1]));
            if (i + 1 < n) d = std::min(d, segment_distance(mid, q[i], q[i + 1]));
            if (d > err) err = d, *worst = prev_gap > gap ? i - 1 : i;
        }
        prev_gap = gap;
    }
    return err;
}

CubicFit fit_cubics(const Vec2* points, std::size_t count, const std::int64_t* ring_offsets,
                    std::size_t rings, double tol, double corner_angle) {
    if (!(std::isfinite(tol) && tol > 0.0))
        fail("tol", "expected a finite number > 0 (canvas units), got " + repr(tol));
    if (!(corner_angle > 0.0 && corner_angle <= 180.0))
        fail("corner_angle", "expected degrees in (0, 180], got " + repr(corner_angle));
    if (rings == 0 || ring_offsets[0] != 0 || ring_offsets[rings] != std::int64_t(count))
        fail("ring_offsets", "expected offsets from 0 to the point count " +
                                 std::to_string(count) + ", one more than the rings");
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
                fitter.fit(ring.data(), n + 1, t, -t);
            } else {
                for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
                    const std::size_t a = corners[k], b = corners[k + 1], m = b - a + 1;
                    const Vec2* q = ring.data() + a;
                    const Vec2 ta = end_tangent(q[0], q[1], m > 2 ? &q[2] : nullptr);
                    const Vec2 tb = end_tangent(q[m - 1], q[m - 2], m > 2 ? &q[m - 3] : nullptr);
                    fitter.fit(q, m, ta, tb);
                }
            }
        }
        f.ring_starts.push_back(std::int64_t(f.ctrl.size() / 4));
    }
    return f;
}

}  // namespace lianpu
