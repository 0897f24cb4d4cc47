#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <glm/geometric.hpp>

#include "lianpu/errors.hpp"
#include "lianpu/flatten.hpp"

using namespace lianpu;

namespace {

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) {
    const Vec2 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * ab));
}

// Largest distance from densely sampled curve points to the polyline.
double max_error(const std::vector<Vec2>& ctrl, const Flattening& f, bool closed) {
    std::vector<Vec2> poly(f.points.begin(), f.points.end());
    if (closed) poly.push_back(poly.front());
    double worst = 0.0;
    for (std::size_t s = 0; s < ctrl.size() / 4; ++s)
        for (int k = 0; k <= 4000; ++k) {
            const Vec2 p = cubic_point(&ctrl[4 * s], k / 4000.0);
            double best = INFINITY;
            for (std::size_t q = 0; q + 1 < poly.size(); ++q)
                best = std::min(best, distance_to_segment(p, poly[q], poly[q + 1]));
            worst = std::max(worst, best);
        }
    return worst;
}

}  // namespace

TEST(Flatten, RandomCubicsStayWithinTolerance) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-50, 50);
    for (int trial = 0; trial < 40; ++trial) {
        std::vector<Vec2> ctrl;
        for (int k = 0; k < 4; ++k) ctrl.emplace_back(u(rng), u(rng));
        for (double tol : {1.0, 0.1, 0.01}) {
            const Flattening f = flatten_cubics(ctrl.data(), 1, tol);
            EXPECT_LE(max_error(ctrl, f, false), tol);
            EXPECT_EQ(f.t.front(), 0.0);
            EXPECT_EQ(f.t.back(), 1.0);
            EXPECT_EQ(f.points.back(), ctrl[3]);
        }
    }
}

TEST(Flatten, DegenerateCurves) {
    const std::vector<std::vector<Vec2>> cases = {
        {{3, 3}, {3, 3}, {3, 3}, {3, 3}},      // a point
        {{0, 0}, {10, 10}, {0, 10}, {10, 0}},  // cusp-like loop
        {{0, 0}, {10, 0}, {-5, 0}, {5, 0}},    // collinear, doubling back
        {{0, 0}, {1, 0}, {2, 0}, {3, 0}},      // a straight line
        {{0, 0}, {0, 0}, {10, 0}, {10, 5}},    // coincident start controls
    };
    for (const auto& ctrl : cases) {
        const Flattening f = flatten_cubics(ctrl.data(), 1, 0.05);
        // A curve that ends where it starts is a closed path.
        EXPECT_LE(max_error(ctrl, f, ctrl[3] == ctrl[0]), 0.05);
    }
    EXPECT_EQ(flatten_cubics(cases[0].data(), 1, 0.05).points.size(), 1u);
    EXPECT_EQ(flatten_cubics(cases[3].data(), 1, 0.05).points.size(), 2u);
}

TEST(Flatten, SharedEndpointsAndClosedPaths) {
    // A closed two-segment path followed by an open one-segment path.
    const std::vector<Vec2> ctrl = {{0, 0},   {0, 10}, {10, 10}, {10, 0}, {10, 0}, {10, -10},
                                    {0, -10}, {0, 0},  {20, 0},  {25, 5}, {30, 5}, {35, 0}};
    const Flattening f = flatten_cubics(ctrl.data(), 3, 0.1);
    for (std::size_t p = 1; p < f.points.size(); ++p) EXPECT_NE(f.points[p], f.points[p - 1]);
    // The closed path does not repeat (0, 0); the open one ends at t = 1.
    EXPECT_EQ(std::count(f.points.begin(), f.points.end(), Vec2(0, 0)), 1);
    EXPECT_EQ(std::count(f.points.begin(), f.points.end(), Vec2(10, 0)), 1);
    EXPECT_EQ(f.segment.back(), 2);
    EXPECT_EQ(f.t.back(), 1.0);
}

TEST(Flatten, BadToleranceIsRefused) {
    const std::vector<Vec2> ctrl = {{0, 0}, {1, 1}, {2, 1}, {3, 0}};
    EXPECT_THROW(flatten_cubics(ctrl.data(), 1, 0.0), InputError);
    EXPECT_THROW(flatten_cubics(ctrl.data(), 1, -1.0), InputError);
    EXPECT_THROW(flatten_cubics(ctrl.data(), 1, NAN), InputError);
    EXPECT_THROW(flatten_cubics(ctrl.data(), 1, 1e-300), InputError);
}
