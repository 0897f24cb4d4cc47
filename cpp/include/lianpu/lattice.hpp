// The FFD lattice of one pattern class: a rational tensor-product Bernstein map over a box.
//
// For a point x inside the box [x0, x1] x [y0, y1] (the boundary counts as inside), with
// s = (x - x0) / W and t = (y - y0) / H, the deformed point is
//
//     x' = x + sum_ij R_ij(s, t) dP_ij,
//     R_ij = w_ij B_i^l(s) B_j^m(t) / sum_kl w_kl B_k^l(s) B_l^m(t)
//
// (Sederberg & Parry 1986; Cai & Yu 2010 eq. 1-2). Points outside the box do not move.
// Written as a displacement, dP = 0 is exactly the identity even with non-unit weights.
//
// Control points are indexed [i, j], i = 0..l along x and j = 0..m along y, and stored
// row-major: flat index k = i * (m + 1) + j. Displacements dP are absolute (canvas units).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bernstein.hpp"
#include "vec2.hpp"

namespace lianpu {

struct Box {
    double x0 = 0, y0 = 0, x1 = 1, y1 = 1;
    double width() const { return x1 - x0; }
    double height() const { return y1 - y0; }
    bool contains(Vec2 p) const { return p.x >= x0 && p.x <= x1 && p.y >= y0 && p.y <= y1; }
};

// Per-point outcome of Lattice::invert.
enum class InverseStatus : std::int8_t {
    inside = 0,       // pre-image in the box, Jacobian determinant > 0
    outside = 1,      // target outside the box with no pre-image inside: source = target
    overlap = 2,      // target outside the box and a pre-image inside too: source = the latter
    fold = 3,         // pre-image in the box where the lattice folds (det <= 0)
    no_preimage = 4,  // nothing maps here: source is NaN
};

// Displacement d(s, t) of the (extended) map and its partial derivatives in s and t.
struct FieldSample {
    Vec2 d, d_s, d_t;
};

// Immutable after construction: every member is const, so threads may share a Lattice.
class Lattice {
  public:
    // weights: (l+1)(m+1) positive values row-major, or empty for unit weights.
    Lattice(Box box, int l, int m, std::vector<double> weights = {});

    const Box& box() const { return box_; }
    int l() const { return l_; }
    int m() const { return m_; }
    int count() const { return (l_ + 1) * (m_ + 1); }
    bool rational() const { return rational_; }
    // Always (l+1)(m+1) values, ones for a non-rational lattice.
    const std::vector<double>& weights() const { return weights_; }
    Vec2 rest_point(int i, int j) const;

    // R: n rows of count() values; zero rows for points outside the box.
    void weights_matrix(const Vec2* points, std::size_t n, double* R) const;

    // out[f * n + p] = deformed points[p] under displacements dP[f * count() ...].
    void deform(const Vec2* points, std::size_t n, const Vec2* dP, std::size_t frames,
                Vec2* out) const;

    // det(d x' / d x) per point; exactly 1 outside the box.
    void jacobian_det(const Vec2* points, std::size_t n, const Vec2* dP, double* det) const;

    // Pre-images of targets under the deformation dP (Newton with the analytic Jacobian).
    void invert(const Vec2* targets, std::size_t n, const Vec2* dP, Vec2* sources,
                InverseStatus* status) const;

    // Backward map for resampling an image that covers the canvas rectangle `rect` with
    // rows x cols pixels (pixel centres at rect.x0 + (c + 0.5) * sx, ...). Writes source
    // positions in pixel coordinates (centre of pixel c at c), ready for cv2.remap, and a
    // status per pixel (unless status is null). Interpolates exact inverses solved on a coarse node
    // grid; the interpolation error is checked against exact solves at every cell centre and the
    // grid is refined until it is at most `tol` pixels there. Pixels without a pre-image
    // get `missing` in both maps.
    void inverse_map(int rows, int cols, const Vec2* dP, Box rect, double tol, float* map_x,
                     float* map_y, InverseStatus* status, float missing = -16.0f) const;

    // --- scalar building blocks (also used by BoundPoints and the tests) ---
    // dP scaled by the weights (w_ij dP_ij), the numerator's coefficients, for `frames` sets
    // of count() displacements.
    std::vector<Vec2> weighted(const Vec2* dP, std::size_t frames = 1) const;
    // The displacement field at (s, t), extended as a rational polynomial beyond the box.
    FieldSample field(double s, double t, const Vec2* dPw) const;
    // Solves x + d(x) = y by damped Newton from x; true when the residual is below
    // newton_tolerance().
    bool newton(Vec2 y, Vec2& x, const Vec2* dPw) const;
    double newton_tolerance() const { return 1e-10 * scale_; }
    // How far outside the box a pre-image still counts as inside it (invert, inverse_map).
    double box_slack() const { return 1e-9 * scale_; }
    // Largest of W, H and 1: the length scale of relative tolerances.
    double scale() const { return scale_; }

  private:
    FieldSample field_at(Vec2 x, const Vec2* dPw) const;  // field() at a canvas point
    Vec2 map_point(Vec2 x, const Vec2* dPw) const;        // extended map x + d(x)
    bool near_box(Vec2 x) const;                          // in the box, within box_slack()
    double det_at(Vec2 x, const Vec2* dPw) const;
    Vec2 robust_seed(Vec2 y, const Vec2* dPw) const;
    InverseStatus classify(Vec2 y, bool converged, Vec2& x, const Vec2* dPw) const;

    Box box_;
    int l_, m_;
    bool rational_;
    std::vector<double> weights_;
    double scale_;
};

// Checks that dP (count() vectors, times `frames`) is finite; names `argument` if not.
void check_displacements(const Lattice& lattice, const Vec2* dP, std::size_t frames,
                         const char* argument);
// Checks that n points are finite; names `argument` and the first bad row if not.
void check_points(const Vec2* points, std::size_t n, const char* argument);

}  // namespace lianpu
