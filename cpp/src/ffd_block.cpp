#include "ffd_block.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lianpu::detail {

// The basis of one block: bs[i * kBlock + k] = B_i^l(s_k) * inside_k / den_k and
// bt[j * kBlock + k] = B_j^m(t_k), so that the displacement of point k is
// sum_i bs_i sum_j bt_j (w_ij dP_ij). Outside points get bs = 0, hence exactly no motion.
// Returns false when a coordinate is not finite.
LIANPU_HOT bool block_basis(const Lattice& lat, const Vec2* points, int count, double* bs,
                               double* bt) {
    const Box& b = lat.box();
    const double inv_w = 1.0 / b.width(), inv_h = 1.0 / b.height();
    double s[kBlock], t[kBlock], inside[kBlock];
    bool finite = true;
    for (int k = 0; k < count; ++k) {
        const double x = points[k].x, y = points[k].y;
        finite &= std::fabs(x) <= std::numeric_limits<double>::max();
        finite &= std::fabs(y) <= std::numeric_limits<double>::max();
        const bool in = x >= b.x0 && x <= b.x1 && y >= b.y0 && y <= b.y1;
        inside[k] = in ? 1.0 : 0.0;
        // Clamped so that the basis of outside (or non-finite) points stays finite.
        s[k] = std::clamp((x - b.x0) * inv_w, 0.0, 1.0);
        t[k] = std::clamp((y - b.y0) * inv_h, 0.0, 1.0);
        if (!(s[k] == s[k])) s[k] = 0.0;  // NaN input: caught by `finite`
        if (!(t[k] == t[k])) t[k] = 0.0;
    }
    const int l = lat.l(), m = lat.m();
    bernstein_block(l, s, count, bs, kBlock);
    bernstein_block(m, t, count, bt, kBlock);
    if (lat.rational()) {
        // den = sum_i bs_i sum_j w_ij bt_j, folded into bs.
        const double* w = lat.weights().data();
        double den[kBlock] = {};
        for (int i = 0; i <= l; ++i) {
            double row[kBlock] = {};
            for (int j = 0; j <= m; ++j) {
                const double wij = w[i * (m + 1) + j];
                for (int k = 0; k < count; ++k) row[k] += wij * bt[j * kBlock + k];
            }
            for (int k = 0; k < count; ++k) den[k] += bs[i * kBlock + k] * row[k];
        }
        for (int k = 0; k < count; ++k) inside[k] /= den[k];
    }
    for (int i = 0; i <= l; ++i)
        for (int k = 0; k < count; ++k) bs[i * kBlock + k] *= inside[k];
    return finite;
}

// out[k] = points[k] + sum_i bs_i sum_j bt_j dPw_ij for one block and one frame.
LIANPU_HOT void block_apply(int l, int m, const double* bs, const double* bt,
                               const Vec2* points, int count, const Vec2* dPw, Vec2* out) {
    double dx[kBlock] = {}, dy[kBlock] = {};
    for (int i = 0; i <= l; ++i) {
        double ax[kBlock] = {}, ay[kBlock] = {};
        for (int j = 0; j <= m; ++j) {
            const Vec2 c = dPw[i * (m + 1) + j];
            const double* btj = bt + j * kBlock;
            for (int k = 0; k < count; ++k) {
                ax[k] += btj[k] * c.x;
                ay[k] += btj[k] * c.y;
            }
        }
        const double* bsi = bs + i * kBlock;
        for (int k = 0; k < count; ++k) {
            dx[k] += bsi[k] * ax[k];
            dy[k] += bsi[k] * ay[k];
        }
    }
    for (int k = 0; k < count; ++k) out[k] = Vec2(points[k].x + dx[k], points[k].y + dy[k]);
}

}  // namespace lianpu::detail
