#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/nearest.hpp"

using namespace lianpu;

namespace {

constexpr double kPi = 3.14159265358979323846;

double brute_force(Vec2 p, const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < a.size(); ++j) {
        const Vec2 ab = b[j] - a[j];
        const double den = glm::dot(ab, ab);
        const double t = den > 0 ? std::clamp(glm::dot(p - a[j], ab) / den, 0.0, 1.0) : 0.0;
        best = std::min(best, glm::length(p - (a[j] + t * ab)));
    }
    return best;
}

void expect_exact(const std::vector<Vec2>& a, const std::vector<Vec2>& b,
                  const std::vector<Vec2>& points) {
    const SegmentGrid grid(a.data(), b.data(), a.size());
    std::vector<double> out(points.size());
    grid.distances(points.data(), points.size(), out.data());
    for (std::size_t i = 0; i < points.size(); ++i) {
        const double want = brute_force(points[i], a, b);
        ASSERT_NEAR(out[i], want, 1e-12 * (1.0 + want)) << "point " << i;
    }
}

}  // namespace

TEST(Nearest, ShortSegmentsAlongACircleMatchBruteForce) {
    // A level line as marching squares gives it: a circle of many short chords.
    std::vector<Vec2> a, b, q;
    const int n = 2000;
    for (int k = 0; k < n; ++k) {
        const double t0 = 2 * kPi * k / n, t1 = 2 * kPi * (k + 1) / n;
        a.emplace_back(100 + 80 * std::cos(t0), 90 + 60 * std::sin(t0));
        b.emplace_back(100 + 80 * std::cos(t1), 90 + 60 * std::sin(t1));
    }
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-100.0, 300.0);
    for (int i = 0; i < 3000; ++i) q.emplace_back(u(rng), u(rng));  // inside, outside, far
    expect_exact(a, b, q);
}

TEST(Nearest, LongAndZeroLengthSegmentsMatchBruteForce) {
    // Long segments are cut into pieces; points (zero-length segments) are kept.
    std::vector<Vec2> a{{0, 0}, {5, 5}, {-50, 20}, {3, 3}},
        b{{1000, 700}, {5, 5}, {60, -40}, {3.5, 3}};
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-2000.0, 2000.0);
    std::vector<Vec2> q{{5, 5}, {3, 3}, {1000, 700}, {1e9, -1e9}};
    for (int i = 0; i < 2000; ++i) q.emplace_back(u(rng), u(rng));
    expect_exact(a, b, q);
}

TEST(Nearest, CollinearAndCoincidentSegments) {
    // A degenerate (flat) bounding box and repeated segments.
    std::vector<Vec2> a, b;
    for (int k = 0; k < 100; ++k) {
        a.emplace_back(k, 0.0);
        b.emplace_back(k + 1, 0.0);
        a.emplace_back(k, 0.0);
        b.emplace_back(k + 1, 0.0);
    }
    std::vector<Vec2> q{{50.5, 0.0}, {50.5, 2.0}, {-3.0, 4.0}, {104.0, -3.0}, {0.0, 0.0}};
    expect_exact(a, b, q);
    const SegmentGrid grid(a.data(), b.data(), a.size());
    double d[5];
    grid.distances(q.data(), q.size(), d);
    EXPECT_EQ(d[0], 0.0);
    EXPECT_EQ(d[1], 2.0);
    EXPECT_EQ(d[2], 5.0);
    EXPECT_EQ(d[3], 5.0);
    EXPECT_EQ(d[4], 0.0);
}

TEST(Nearest, OnePointSet) {
    const Vec2 p{2.0, -1.0};
    const SegmentGrid grid(&p, &p, 1);
    const Vec2 q{5.0, 3.0};
    double d;
    grid.distances(&q, 1, &d);
    EXPECT_EQ(d, 5.0);
}

TEST(Nearest, RefusesBadInput) {
    const Vec2 ok{0, 0}, bad{std::nan(""), 0};
    EXPECT_THROW(SegmentGrid(&ok, &ok, 0), InputError);
    EXPECT_THROW(SegmentGrid(&bad, &ok, 1), InputError);
    EXPECT_THROW(SegmentGrid(&ok, &bad, 1), InputError);
    const Vec2 low{-1e308, 0}, high{1e308, 0};
    EXPECT_THROW(SegmentGrid(&low, &high, 1), InputError);  // the extent overflows
    const SegmentGrid grid(&ok, &ok, 1);
    double d;
    const Vec2 inf{std::numeric_limits<double>::infinity(), 0};
    EXPECT_THROW(grid.distances(&inf, 1, &d), InputError);
}
