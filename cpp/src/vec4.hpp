// Four doubles in one vector register (GCC vector extensions: one AVX2 register in the
// x86-64-v3 clones, a pair of SSE2 registers in the baseline ones), for the kernels that
// process four independent values at a time. Private to cpp/src.
#pragma once

#include <cstdint>
#include <cstring>

#include "lianpu/simd.hpp"

namespace lianpu::detail {

typedef double V4 __attribute__((vector_size(32)));
typedef long long I4 __attribute__((vector_size(32)));
typedef float F4 __attribute__((vector_size(16)));           // four floats, for cheap estimates
typedef std::int32_t Int4 __attribute__((vector_size(16)));  // an F4's lanes as integers

LIANPU_INLINE V4 splat4(double v) { return V4{v, v, v, v}; }

// Unaligned: the callers index arrays at any offset.
LIANPU_INLINE V4 load4(const double* p) {
    V4 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}
LIANPU_INLINE void store4(double* p, V4 v) { std::memcpy(p, &v, sizeof v); }

LIANPU_INLINE V4 max4(V4 a, V4 b) { return a > b ? a : b; }
LIANPU_INLINE V4 min4(V4 a, V4 b) { return a < b ? a : b; }
LIANPU_INLINE V4 abs4(V4 a) { return a < 0.0 ? -a : a; }
LIANPU_INLINE V4 sqrt4(V4 a) {
    return V4{__builtin_sqrt(a[0]), __builtin_sqrt(a[1]), __builtin_sqrt(a[2]),
              __builtin_sqrt(a[3])};
}

LIANPU_INLINE F4 sqrtf4(F4 a) {
    return F4{__builtin_sqrtf(a[0]), __builtin_sqrtf(a[1]), __builtin_sqrtf(a[2]),
              __builtin_sqrtf(a[3])};
}
LIANPU_INLINE F4 to_float4(V4 a) { return __builtin_convertvector(a, F4); }
LIANPU_INLINE V4 to_double4(F4 a) { return __builtin_convertvector(a, V4); }

// Four points stored as x, y pairs (p[0..7] = x0, y0, ..., x3, y3), in and out of one
// vector of x and one of y: two unaligned loads or stores and two shuffles.
LIANPU_INLINE void load_xy4(const double* p, V4& x, V4& y) {
    const V4 a = load4(p), b = load4(p + 4);
    x = __builtin_shuffle(a, b, I4{0, 2, 4, 6});
    y = __builtin_shuffle(a, b, I4{1, 3, 5, 7});
}
LIANPU_INLINE void store_xy4(double* p, V4 x, V4 y) {
    store4(p, __builtin_shuffle(x, y, I4{0, 4, 1, 5}));
    store4(p + 4, __builtin_shuffle(x, y, I4{2, 6, 3, 7}));
}

// Whether every lane is 0.0: the test of a running sum of x * 0.0 terms, NaN as soon as one
// x is not finite.
LIANPU_INLINE bool all_zero4(V4 a) {
    return a[0] == 0.0 && a[1] == 0.0 && a[2] == 0.0 && a[3] == 0.0;
}

// The number of lanes set in a comparison result (lanes are 0 or -1).
LIANPU_INLINE int count4(I4 mask) {
    return -static_cast<int>(mask[0] + mask[1] + mask[2] + mask[3]);
}

}  // namespace lianpu::detail
