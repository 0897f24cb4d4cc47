#include "lianpu/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>
#include <glm/matrix.hpp>

#include "ffd_block.hpp"
#include "jacobian.hpp"
#include "lianpu/errors.hpp"

namespace lianpu {

namespace {

bool finite(double v) { return std::fabs(v) <= std::numeric_limits<double>::max(); }
bool finite(Vec2 p) { return finite(p.x) && finite(p.y); }

}  // namespace

void check_points(const Vec2* points, std::size_t n, const char* argument) {
    for (std::size_t p = 0; p < n; ++p)
        if (!finite(points[p]))
            fail(argument, "expected finite coordinates, got (" + repr(points[p].x) + ", " +
                               repr(points[p].y) + ") in row " + std::to_string(p));
}

void check_displacements(const Lattice& lattice, const Vec2* dP, std::size_t frames,
                         const char* argument) {
    const std::size_t k = lattice.count();
    for (std::size_t q = 0; q < frames * k; ++q)
        if (!finite(dP[q]))
            fail(argument, "expected finite displacements, got a non-finite value at control "
                           "point [" +
                               std::to_string((q % k) / (lattice.m() + 1)) + ", " +
                               std::to_string(q % (lattice.m() + 1)) + "]" +
                               (frames > 1 ? " of frame " + std::to_string(q / k) : ""));
}

Lattice::Lattice(Box box, int l, int m, std::vector<double> weights)
    : box_(box), l_(l), m_(m), rational_(!weights.empty()), weights_(std::move(weights)) {
    if (!(finite(box.x0) && finite(box.y0) && finite(box.x1) && finite(box.y1)))
        fail("box", "expected finite (x0, y0, x1, y1)");
    // Finite corners can still be a box too wide for a double: the parameters would be NaN.
    if (!finite(box.x1 - box.x0) || !finite(box.y1 - box.y0))
        fail("box", "expected a width and height below 1.8e308, got (" + repr(box.x0) + ", " +
                        repr(box.y0) + ", " + repr(box.x1) + ", " + repr(box.y1) + ")");
    if (!(box.x1 > box.x0) || !(box.y1 > box.y0))
        fail("box", "expected x1 > x0 and y1 > y0 (a box of positive area), got (" + repr(box.x0) +
                        ", " + repr(box.y0) + ", " + repr(box.x1) + ", " + repr(box.y1) + ")");
    if (l < 1 || l > kMaxDegree || m < 1 || m > kMaxDegree)
        fail("degree", "expected degrees (l, m) in 1.." + std::to_string(kMaxDegree) + ", got (" +
                           std::to_string(l) + ", " + std::to_string(m) + ")");
    const auto k = static_cast<std::size_t>(count());
    if (rational_) {
        if (weights_.size() != k)
            fail("weights", "expected " + std::to_string(k) + " values, got " +
                                std::to_string(weights_.size()));
        for (std::size_t q = 0; q < k; ++q)
            if (!(weights_[q] > 0.0) || !finite(weights_[q]))
                fail("weights", "expected finite positive weights, got " + repr(weights_[q]) +
                                    " at [" + std::to_string(q / (m + 1)) + ", " +
                                    std::to_string(q % (m + 1)) + "]");
        // Equal weights cancel exactly: take the cheaper non-rational path.
        if (std::all_of(weights_.begin(), weights_.end(),
                        [&](double w) { return w == weights_[0]; })) {
            rational_ = false;
        }
    } else {
        weights_.assign(k, 1.0);
    }
    scale_ = std::max({box.width(), box.height(), 1.0});
}

Vec2 Lattice::rest_point(int i, int j) const {
    return {box_.x0 + box_.width() * i / l_, box_.y0 + box_.height() * j / m_};
}

std::vector<Vec2> Lattice::weighted(const Vec2* dP, std::size_t frames) const {
    const std::size_t k = count();
    std::vector<Vec2> out(dP, dP + frames * k);
    if (rational_)
        for (std::size_t q = 0; q < frames * k; ++q) out[q] *= weights_[q % k];
    return out;
}

void Lattice::weights_matrix(const Vec2* points, std::size_t n, double* R) const {
    check_points(points, n, "points");
    const int k_count = count();
    double bs[kMaxDegree + 1], bt[kMaxDegree + 1];
    for (std::size_t p = 0; p < n; ++p) {
        double* row = R + p * k_count;
        if (!box_.contains(points[p])) {
            std::fill(row, row + k_count, 0.0);
            continue;
        }
        bernstein(l_, (points[p].x - box_.x0) / box_.width(), bs);
        bernstein(m_, (points[p].y - box_.y0) / box_.height(), bt);
        double den = 0.0;
        for (int i = 0; i <= l_; ++i)
            for (int j = 0; j <= m_; ++j) {
                const int q = i * (m_ + 1) + j;
                row[q] = weights_[q] * bs[i] * bt[j];
                den += row[q];
            }
        if (rational_)
            for (int q = 0; q < k_count; ++q) row[q] /= den;
    }
}

void Lattice::deform(const Vec2* points, std::size_t n, const Vec2* dP, std::size_t frames,
                     Vec2* out) const {
    check_displacements(*this, dP, frames, "dP");
    const auto dPw = weighted(dP, frames);
    if (!detail::deform_points(*this, points, n, dPw.data(), frames, out, n))
        check_points(points, n, "points");
}

FieldSample Lattice::field(double s, double t, const Vec2* dPw) const {
    double bs[kMaxDegree + 1], dbs[kMaxDegree + 1], bt[kMaxDegree + 1], dbt[kMaxDegree + 1];
    bernstein_with_derivative(l_, s, bs, dbs);
    bernstein_with_derivative(m_, t, bt, dbt);
    Vec2 num(0.0), num_s(0.0), num_t(0.0);
    double den = 0.0, den_s = 0.0, den_t = 0.0;
    for (int i = 0; i <= l_; ++i) {
        Vec2 row(0.0), row_t(0.0);
        double wrow = 0.0, wrow_t = 0.0;
        for (int j = 0; j <= m_; ++j) {
            const Vec2 c = dPw[i * (m_ + 1) + j];
            row += bt[j] * c;
            row_t += dbt[j] * c;
            if (rational_) {
                const double w = weights_[i * (m_ + 1) + j];
                wrow += w * bt[j];
                wrow_t += w * dbt[j];
            }
        }
        num += bs[i] * row;
        num_s += dbs[i] * row;
        num_t += bs[i] * row_t;
        if (rational_) {
            den += bs[i] * wrow;
            den_s += dbs[i] * wrow;
            den_t += bs[i] * wrow_t;
        }
    }
    if (!rational_) return {num, num_s, num_t};  // sum_kl B_k B_l = 1 identically
    const Vec2 d = num / den;
    return {d, (num_s - d * den_s) / den, (num_t - d * den_t) / den};
}

FieldSample Lattice::field_at(Vec2 x, const Vec2* dPw) const {
    return field((x.x - box_.x0) / box_.width(), (x.y - box_.y0) / box_.height(), dPw);
}

Vec2 Lattice::map_point(Vec2 x, const Vec2* dPw) const { return x + field_at(x, dPw).d; }

bool Lattice::near_box(Vec2 x) const {
    const double slack = box_slack();
    return x.x >= box_.x0 - slack && x.x <= box_.x1 + slack && x.y >= box_.y0 - slack &&
           x.y <= box_.y1 + slack;
}

double Lattice::det_at(Vec2 x, const Vec2* dPw) const {
    return glm::determinant(detail::jacobian(field_at(x, dPw), box_));
}

void Lattice::jacobian_det(const Vec2* points, std::size_t n, const Vec2* dP, double* det) const {
    check_points(points, n, "points");
    check_displacements(*this, dP, 1, "dP");
    const auto dPw = weighted(dP);
    for (std::size_t p = 0; p < n; ++p)
        det[p] = box_.contains(points[p]) ? det_at(points[p], dPw.data()) : 1.0;
}

bool Lattice::newton(Vec2 y, Vec2& x, const Vec2* dPw) const {
    constexpr int kMaxIterations = 40;
    Vec2 r = map_point(x, dPw) - y;
    double residual = glm::length(r);
    // Iterate to machine precision (quadratic convergence makes that one or two steps past
    // the tolerance); stop when the residual no longer decreases.
    for (int it = 0; it < kMaxIterations && residual > 0.0; ++it) {
        const glm::dmat2 J = detail::jacobian(field_at(x, dPw), box_);
        const double det = glm::determinant(J);
        if (!(std::fabs(det) > 1e-300)) break;
        // J^-1 r by Cramer's rule.
        const Vec2 step((J[1][1] * r.x - J[1][0] * r.y) / det,
                        (J[0][0] * r.y - J[0][1] * r.x) / det);
        if (!(glm::length(step) > 1e-16 * scale_)) break;
        // Backtracking: halve the step until the residual decreases.
        double lambda = 1.0;
        Vec2 candidate, rc;
        double rc_norm = 0.0;
        for (int halvings = 0;; ++halvings) {
            candidate = x - lambda * step;
            rc = map_point(candidate, dPw) - y;
            rc_norm = glm::length(rc);
            if (rc_norm < residual || halvings == 30) break;
            lambda *= 0.5;
        }
        if (!(rc_norm < residual)) break;  // no progress: stop where we are
        x = candidate;
        r = rc;
        residual = rc_norm;
    }
    return residual <= newton_tolerance();
}

Vec2 Lattice::robust_seed(Vec2 y, const Vec2* dPw) const {
    // The closest image among a grid of sample points a little finer than the lattice.
    const int nx = 2 * l_ + 3, ny = 2 * m_ + 3;
    Vec2 best = y;
    double best_distance = std::numeric_limits<double>::infinity();
    for (int a = 0; a < nx; ++a)
        for (int b = 0; b < ny; ++b) {
            const Vec2 p(box_.x0 + box_.width() * a / (nx - 1),
                         box_.y0 + box_.height() * b / (ny - 1));
            const double dist = glm::length(map_point(p, dPw) - y);
            if (dist < best_distance) best_distance = dist, best = p;
        }
    return best;
}

InverseStatus Lattice::classify(Vec2 y, bool converged, Vec2& x, const Vec2* dPw) const {
    const bool y_outside = !box_.contains(y);
    if (converged && near_box(x)) {
        x = glm::clamp(x, Vec2(box_.x0, box_.y0), Vec2(box_.x1, box_.y1));
        if (!(det_at(x, dPw) > 0.0)) return InverseStatus::fold;
        return y_outside ? InverseStatus::overlap : InverseStatus::inside;
    }
    if (y_outside) {
        x = y;
        return InverseStatus::outside;
    }
    x = Vec2(std::numeric_limits<double>::quiet_NaN());
    return InverseStatus::no_preimage;
}

void Lattice::invert(const Vec2* targets, std::size_t n, const Vec2* dP, Vec2* sources,
                     InverseStatus* status) const {
    check_points(targets, n, "targets");
    check_displacements(*this, dP, 1, "dP");
    const auto dPw = weighted(dP);
    for (std::size_t p = 0; p < n; ++p) {
        const Vec2 y = targets[p];
        // First guess: one fixed-point step x = y - d(y); if Newton fails from there or
        // lands outside the box, try again from the closest sample of the box.
        Vec2 x = y - (map_point(y, dPw.data()) - y);
        bool ok = newton(y, x, dPw.data());
        if (!ok || !near_box(x)) {
            Vec2 x2 = robust_seed(y, dPw.data());
            if (newton(y, x2, dPw.data()) && (near_box(x2) || !ok)) x = x2, ok = true;
        }
        status[p] = classify(y, ok, x, dPw.data());
        sources[p] = x;
    }
}

}  // namespace lianpu
