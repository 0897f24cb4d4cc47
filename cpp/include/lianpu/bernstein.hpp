// Bernstein polynomials B_i^n(s) = C(n, i) s^i (1 - s)^(n - i) and their derivatives.
#pragma once

#include <array>
#include <cstddef>

namespace lianpu {

constexpr int kMaxDegree = 12;

// Binomial rows C(n, 0..n) for every n <= kMaxDegree, exact in double, built at compile
// time (Pascal's triangle).
struct BinomialTable {
    std::array<std::array<double, kMaxDegree + 1>, kMaxDegree + 1> c{};
    constexpr BinomialTable() {
        for (int n = 0; n <= kMaxDegree; ++n) {
            c[n][0] = 1.0;
            for (int i = 1; i <= n; ++i) c[n][i] = c[n - 1][i - 1] + (i < n ? c[n - 1][i] : 0.0);
        }
    }
};
inline constexpr BinomialTable kBinomials{};
inline const BinomialTable& binomials() { return kBinomials; }

// b[i] = B_i^n(s), i = 0..n, for any real s (the polynomial extends beyond [0, 1]).
inline void bernstein(int n, double s, double* b) {
    const double u = 1.0 - s;
    const auto& c = binomials().c[n];
    // b[i] holds s^i first, then is multiplied by u^(n-i) from the top down.
    double p = 1.0;
    for (int i = 0; i <= n; ++i, p *= s) b[i] = p;
    double q = 1.0;
    for (int i = n; i >= 0; --i, q *= u) b[i] *= q * c[i];
}

// b[i] = B_i^n(s) and db[i] = d/ds B_i^n(s) = n (B_{i-1}^{n-1}(s) - B_i^{n-1}(s)).
inline void bernstein_with_derivative(int n, double s, double* b, double* db) {
    double lower[kMaxDegree + 1];
    bernstein(n - 1, s, lower);
    const double u = 1.0 - s;
    for (int i = 0; i <= n; ++i) {
        const double left = i > 0 ? lower[i - 1] : 0.0;
        const double right = i < n ? lower[i] : 0.0;
        b[i] = u * right + s * left;
        db[i] = n * (left - right);
    }
}

}  // namespace lianpu
