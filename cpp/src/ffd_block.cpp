#include "ffd_block.hpp"

#include <algorithm>
#include <vector>

#include "lianpu/simd.hpp"
#include "vec4.hpp"

namespace lianpu::detail {

namespace {

static_assert(kChunk == 4, "one V4 per quantity");

// The x and y coordinates of up to four points; a short chunk repeats its last point
// (valid memory, never stored).
LIANPU_INLINE void load_points(const Vec2* points, int count, V4& x, V4& y) {
    if (count == kChunk) {
        load_xy4(&points[0].x, x, y);
        return;
    }
    double buffer[8];
    for (int k = 0; k < kChunk; ++k) {
        const Vec2 p = points[k < count ? k : count - 1];
        buffer[2 * k] = p.x, buffer[2 * k + 1] = p.y;
    }
    load_xy4(buffer, x, y);
}

LIANPU_INLINE void store_points(Vec2* out, int count, V4 x, V4 y) {
    if (count == kChunk) {
        store_xy4(&out[0].x, x, y);
        return;
    }
    double buffer[8];
    store_xy4(buffer, x, y);
    for (int k = 0; k < count; ++k) out[k] = Vec2(buffer[2 * k], buffer[2 * k + 1]);
}

// Parameters clamped to [0, 1] (so that the basis of outside points stays finite), the
// exact box test on the coordinates (1.0 inside, 0.0 outside), and a running sum that
// turns NaN when a coordinate is not finite (x * 0 is NaN exactly then).
LIANPU_INLINE void setup(const Box& b, V4 inv_w, V4 inv_h, V4 x, V4 y, V4& s, V4& t, V4& inside,
                         V4& poison) {
    poison += x * 0.0 + y * 0.0;
    const I4 in = (x >= b.x0) & (x <= b.x1) & (y >= b.y0) & (y <= b.y1);  // all-ones lanes
    inside = in ? splat4(1.0) : splat4(0.0);
    s = (x - b.x0) * inv_w;
    t = (y - b.y0) * inv_h;
    // max(0, NaN) is 0 with this comparison order.
    s = s > 0.0 ? s : splat4(0.0);
    t = t > 0.0 ? t : splat4(0.0);
    s = s < 1.0 ? s : splat4(1.0);
    t = t < 1.0 ? t : splat4(1.0);
}

// b[i] = B_i^n(s); N > 0 fixes the degree at compile time, N = 0 takes it from n.
template <int N>
LIANPU_INLINE void basis(int n, V4 s, V4* b) {
    if constexpr (N > 0) n = N;
    const auto& c = binomials().c[n];
    b[0] = splat4(1.0);
#pragma GCC unroll 16
    for (int i = 1; i <= n; ++i) b[i] = b[i - 1] * s;
    V4 q = splat4(1.0);  // (1 - s)^(n - i) while row i is finished
    const V4 u = 1.0 - s;
#pragma GCC unroll 16
    for (int i = n; i >= 0; --i) {
        b[i] *= q * c[i];
        q *= u;
    }
}

// Folds inside / den into bs (den = sum_i bs_i sum_j w_ij bt_j for rational lattices).
template <int L, int M>
LIANPU_INLINE void normalise(const Lattice& lat, V4* bs, const V4* bt, V4 inside) {
    const int l = L > 0 ? L : lat.l(), m = M > 0 ? M : lat.m();
    if (lat.rational()) {
        const double* w = lat.weights().data();
        V4 den = splat4(0.0);
#pragma GCC unroll 16
        for (int i = 0; i <= l; ++i) {
            V4 row = splat4(0.0);
#pragma GCC unroll 16
            for (int j = 0; j <= m; ++j) row += w[i * (m + 1) + j] * bt[j];
            den += bs[i] * row;
        }
        inside /= den;
    }
#pragma GCC unroll 16
    for (int i = 0; i <= l; ++i) bs[i] *= inside;
}

// dPw with every coordinate splatted across a register, so that the products in combine()
// take their displacement straight from memory.
// (Plain doubles, four per value: a std::vector<V4> would drop V4's 32-byte alignment,
// since GCC ignores attributes on template arguments.)
struct Splat {
    std::vector<double> x, y;
    Splat(const Vec2* dPw, std::size_t n) : x(kChunk * n), y(kChunk * n) {
        for (std::size_t q = 0; q < n; ++q)
            for (int k = 0; k < kChunk; ++k)
                x[kChunk * q + k] = dPw[q].x, y[kChunk * q + k] = dPw[q].y;
    }
    const double* x_of(std::size_t frame, int count) const {
        return x.data() + kChunk * frame * count;
    }
    const double* y_of(std::size_t frame, int count) const {
        return y.data() + kChunk * frame * count;
    }
};

// The displacement sum_i bs_i sum_j bt_j dPw_ij of a chunk (cx, cy: one frame of Splat).
// Even and odd terms go to separate accumulators: the sums are latency-bound, and two
// chains halve their depth.
template <int L, int M>
LIANPU_INLINE void combine(int l, int m, const V4* bs, const V4* bt, const double* cx,
                           const double* cy, V4& dx, V4& dy) {
    if constexpr (L > 0) l = L;
    if constexpr (M > 0) m = M;
    V4 dx0 = splat4(0.0), dy0 = splat4(0.0), dx1 = splat4(0.0), dy1 = splat4(0.0);
#pragma GCC unroll 16
    for (int i = 0; i <= l; ++i) {
        V4 ax0 = splat4(0.0), ay0 = splat4(0.0), ax1 = splat4(0.0), ay1 = splat4(0.0);
        const double* rx = cx + kChunk * i * (m + 1);
        const double* ry = cy + kChunk * i * (m + 1);
#pragma GCC unroll 16
        for (int j = 0; j + 1 <= m; j += 2) {
            ax0 += bt[j] * load4(rx + kChunk * j);
            ay0 += bt[j] * load4(ry + kChunk * j);
            ax1 += bt[j + 1] * load4(rx + kChunk * (j + 1));
            ay1 += bt[j + 1] * load4(ry + kChunk * (j + 1));
        }
        if ((m + 1) % 2) {
            ax0 += bt[m] * load4(rx + kChunk * m);
            ay0 += bt[m] * load4(ry + kChunk * m);
        }
        const V4 ax = ax0 + ax1, ay = ay0 + ay1;
        if (i % 2) {
            dx1 += bs[i] * ax;
            dy1 += bs[i] * ay;
        } else {
            dx0 += bs[i] * ax;
            dy0 += bs[i] * ay;
        }
    }
    dx = dx0 + dx1;
    dy = dy0 + dy1;
}

template <int L, int M>
LIANPU_INLINE bool deform_with(const Lattice& lat, const Vec2* points, std::size_t n,
                               const Vec2* dPw, std::size_t frames, Vec2* out, std::size_t stride,
                               bool displacement) {
    const Box& b = lat.box();
    const V4 inv_w = splat4(1.0 / b.width()), inv_h = splat4(1.0 / b.height());
    const int l = lat.l(), m = lat.m(), k_count = lat.count();
    const Splat c(dPw, frames * k_count);
    V4 poison = splat4(0.0);
    V4 bs[kMaxDegree + 1], bt[kMaxDegree + 1];
    for (std::size_t p = 0; p < n; p += kChunk) {
        const int count = static_cast<int>(std::min<std::size_t>(kChunk, n - p));
        V4 x, y, s, t, inside;
        load_points(points + p, count, x, y);
        setup(b, inv_w, inv_h, x, y, s, t, inside, poison);
        basis<L>(l, s, bs);
        basis<M>(m, t, bt);
        normalise<L, M>(lat, bs, bt, inside);
        for (std::size_t f = 0; f < frames; ++f) {
            V4 dx, dy;
            combine<L, M>(l, m, bs, bt, c.x_of(f, k_count), c.y_of(f, k_count), dx, dy);
            if (displacement)
                store_points(out + f * stride + p, count, dx, dy);
            else
                store_points(out + f * stride + p, count, x + dx, y + dy);
        }
    }
    return all_zero4(poison);
}

// (A table laid out by hand, so clang-format leaves it.)
// clang-format off
// Expands to `return FN<L, M> ARGS;` for the lattice's degree when both are at most
// kFixedDegree, else `return FN<0, 0> ARGS;` (the generic path).
#define LIANPU_CASE(FN, ARGS, L, M) \
    case (L)*16 + (M):              \
        return FN<L, M> ARGS;
#define LIANPU_ROW(FN, ARGS, L)                                                        \
    LIANPU_CASE(FN, ARGS, L, 1) LIANPU_CASE(FN, ARGS, L, 2) LIANPU_CASE(FN, ARGS, L, 3) \
    LIANPU_CASE(FN, ARGS, L, 4) LIANPU_CASE(FN, ARGS, L, 5)
#define LIANPU_DISPATCH(LAT, FN, ARGS)                                                 \
    static_assert(kFixedDegree == 5, "the case table lists degrees 1..5");             \
    switch ((LAT).l() * 16 + (LAT).m()) {                                              \
        LIANPU_ROW(FN, ARGS, 1) LIANPU_ROW(FN, ARGS, 2) LIANPU_ROW(FN, ARGS, 3)        \
        LIANPU_ROW(FN, ARGS, 4) LIANPU_ROW(FN, ARGS, 5) default: return FN<0, 0> ARGS;  \
    }
// clang-format on

}  // namespace

LIANPU_HOT bool deform_points(const Lattice& lat, const Vec2* points, std::size_t n,
                              const Vec2* dPw, std::size_t frames, Vec2* out, std::size_t stride,
                              bool displacement) {
    LIANPU_DISPATCH(lat, deform_with, (lat, points, n, dPw, frames, out, stride, displacement))
}

#undef LIANPU_DISPATCH
#undef LIANPU_ROW
#undef LIANPU_CASE

}  // namespace lianpu::detail
