#include <gtest/gtest.h>

#include <cmath>

#include "lianpu/bernstein.hpp"

using namespace lianpu;

TEST(Bernstein, PartitionOfUnityAndSymmetry) {
    for (int n = 1; n <= kMaxDegree; ++n)
        for (double s : {0.0, 0.1, 0.37, 0.5, 0.93, 1.0}) {
            double b[kMaxDegree + 1], r[kMaxDegree + 1];
            bernstein(n, s, b);
            bernstein(n, 1.0 - s, r);
            double sum = 0.0;
            for (int i = 0; i <= n; ++i) {
                sum += b[i];
                EXPECT_NEAR(b[i], r[n - i], 1e-15);
            }
            EXPECT_NEAR(sum, 1.0, 1e-14);
        }
}

TEST(Bernstein, EndpointsAreExact) {
    for (int n = 1; n <= kMaxDegree; ++n) {
        double b[kMaxDegree + 1];
        bernstein(n, 0.0, b);
        EXPECT_EQ(b[0], 1.0);
        for (int i = 1; i <= n; ++i) EXPECT_EQ(b[i], 0.0);
        bernstein(n, 1.0, b);
        EXPECT_EQ(b[n], 1.0);
        for (int i = 0; i < n; ++i) EXPECT_EQ(b[i], 0.0);
    }
}

TEST(Bernstein, DerivativeMatchesFiniteDifferences) {
    const double h = 1e-6;
    for (int n = 1; n <= 8; ++n)
        for (double s : {0.2, 0.5, 0.77}) {
            double b[kMaxDegree + 1], db[kMaxDegree + 1], bp[kMaxDegree + 1], bm[kMaxDegree + 1];
            bernstein_with_derivative(n, s, b, db);
            bernstein(n, s + h, bp);
            bernstein(n, s - h, bm);
            for (int i = 0; i <= n; ++i) EXPECT_NEAR(db[i], (bp[i] - bm[i]) / (2 * h), 1e-7);
        }
}
