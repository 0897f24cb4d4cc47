#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include "lianpu/cubic_fit.hpp"
#include "lianpu/errors.hpp"
#include "lianpu/flatten.hpp"

using namespace lianpu;

namespace {

constexpr double kPi = 3.14159265358979323846;

CubicFit fit_one(const std::vector<Vec2>& ring, double tol, double corner_angle = 35.0) {
    const std::int64_t offsets[2] = {0, std::int64_t(ring.size())};
    return fit_cubics(ring.data(), ring.size(), offsets, 1, tol, corner_angle);
}

std::vector<Vec2> circle(double r, int n) {
    std::vector<Vec2> out;
    for (int k = 0; k < n; ++k)
        out.emplace_back(r * std::cos(2 * kPi * k / n), r * std::sin(2 * kPi * k / n));
    return out;
}

// Largest distance of densely sampled points of the chain from the circle of radius r.
double circle_error(const CubicFit& f, double r) {
    double worst = 0.0;
    for (std::size_t s = 0; s < f.ctrl.size() / 4; ++s)
        for (int k = 0; k <= 200; ++k)
            worst =
                std::max(worst, std::fabs(glm::length(cubic_point(&f.ctrl[4 * s], k / 200.0)) - r));
    return worst;
}

void expect_closed_chain(const CubicFit& f) {
    const std::size_t S = f.ctrl.size() / 4;
    ASSERT_GE(S, 1u);
    for (std::size_t s = 0; s + 1 < S; ++s) EXPECT_EQ(f.ctrl[4 * s + 3], f.ctrl[4 * s + 4]);
    EXPECT_EQ(f.ctrl[4 * S - 1], f.ctrl[0]);
}

void expect_fails(const std::vector<Vec2>& pts, std::vector<std::int64_t> offsets, double tol,
                  double corner, const std::string& argument) {
    try {
        fit_cubics(pts.data(), pts.size(), offsets.data(), offsets.size() - 1, tol, corner);
        ADD_FAILURE() << "no error for " << argument;
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(argument + ": ", 0), 0u) << e.what();
    }
}

}  // namespace

TEST(CubicFit, SquareIsFourLines) {
    const std::vector<Vec2> square = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
    const CubicFit f = fit_one(square, 0.1);
    ASSERT_EQ(f.ctrl.size(), 16u);
    EXPECT_EQ(f.ring_starts, (std::vector<std::int64_t>{0, 4}));
    for (int s = 0; s < 4; ++s) {
        const Vec2* c = &f.ctrl[4 * s];
        EXPECT_EQ(c[0], square[s]);
        EXPECT_EQ(c[1], c[0] + (c[3] - c[0]) / 3.0);  // exactly what an SVG L reads as
        EXPECT_EQ(c[2], c[3] - (c[3] - c[0]) / 3.0);
    }
    expect_closed_chain(f);
}

TEST(CubicFit, CollinearPointsOnAnEdgeStayOneLine) {
    std::vector<Vec2> ring;
    for (int k = 0; k <= 10; ++k) ring.emplace_back(k, 0);  // the bottom edge, subdivided
    ring.emplace_back(10, 5);
    ring.emplace_back(0, 5);
    const CubicFit f = fit_one(ring, 0.01);
    EXPECT_EQ(f.ctrl.size(), 16u);  // four edges, whatever the vertices along them
    expect_closed_chain(f);
}

TEST(CubicFit, CircleWithinToleranceFewSegmentsG1) {
    for (double tol : {0.1, 0.01, 0.001}) {
        const double r = 50.0;
        // Vertices so dense that the polyline is within tol / 10 of the circle.
        const int n = int(std::ceil(kPi / std::acos(1.0 - tol / 10.0 / r)));
        const CubicFit f = fit_one(circle(r, n), tol);
        expect_closed_chain(f);
        EXPECT_LE(circle_error(f, r), tol * 1.1) << "tol " << tol;
        const std::size_t S = f.ctrl.size() / 4;
        EXPECT_LE(S, tol >= 0.01 ? 8u : 16u) << "tol " << tol;
        for (std::size_t s = 0; s < S; ++s) {  // G1: the handles at every join are aligned
            const Vec2 in = glm::normalize(f.ctrl[4 * s + 3] - f.ctrl[4 * s + 2]);
            const Vec2 out =
                glm::normalize(f.ctrl[4 * ((s + 1) % S) + 1] - f.ctrl[4 * ((s + 1) % S)]);
            EXPECT_GT(glm::dot(in, out), 1.0 - 1e-12) << "join " << s << ", tol " << tol;
        }
    }
}

TEST(CubicFit, CornersAreKept) {
    // A lens: two circular arcs meeting at corners (90 degrees between their tangents).
    std::vector<Vec2> ring;
    const double r = 40.0;
    for (int k = 0; k < 100; ++k) {
        const double a = kPi / 4 + kPi / 2 * k / 100.0;
        ring.emplace_back(r * std::cos(a), r * std::sin(a) - r * std::sqrt(0.5));
    }
    for (int k = 0; k < 100; ++k) {
        const double a = -3 * kPi / 4 + kPi / 2 * k / 100.0;
        ring.emplace_back(r * std::cos(a), r * std::sin(a) + r * std::sqrt(0.5));
    }
    const CubicFit f = fit_one(ring, 0.05);
    expect_closed_chain(f);
    const std::size_t S = f.ctrl.size() / 4;
    int corners = 0;
    for (std::size_t s = 0; s < S; ++s) {
        const Vec2 in = glm::normalize(f.ctrl[4 * s + 3] - f.ctrl[4 * s + 2]);
        const Vec2 out = glm::normalize(f.ctrl[4 * ((s + 1) % S) + 1] - f.ctrl[4 * ((s + 1) % S)]);
        if (glm::dot(in, out) < 0.9) {
            ++corners;
            EXPECT_NEAR(glm::dot(in, out), 0.0, 0.05);  // the corner's own angle, 90 degrees
        }
    }
    EXPECT_EQ(corners, 2);
}

TEST(CubicFit, TinyRingsAndRepeatedPoints) {
    const CubicFit one = fit_one({{3, 4}}, 0.1);
    ASSERT_EQ(one.ctrl.size(), 4u);
    for (const Vec2& p : one.ctrl) EXPECT_EQ(p, Vec2(3, 4));
    const CubicFit two = fit_one({{0, 0}, {6, 0}, {6, 0}, {0, 0}}, 0.1);  // repeats dropped
    ASSERT_EQ(two.ctrl.size(), 8u);
    EXPECT_EQ(two.ctrl[3], Vec2(6, 0));
    expect_closed_chain(two);
    // Several rings: each closes on its own, and ring_starts counts their segments.
    const std::vector<Vec2> pts = {{0, 0}, {1, 0}, {1, 1}, {5, 5}, {9, 9}};
    const std::int64_t offsets[3] = {0, 3, 5};
    const CubicFit f = fit_cubics(pts.data(), pts.size(), offsets, 2, 0.1, 35.0);
    EXPECT_EQ(f.ring_starts, (std::vector<std::int64_t>{0, 3, 5}));
}

TEST(CubicFit, BadInputNamesTheArgument) {
    const std::vector<Vec2> pts = {{0, 0}, {1, 0}, {1, 1}};
    expect_fails(pts, {0, 3}, 0.0, 35.0, "tol");
    expect_fails(pts, {0, 3}, -1.0, 35.0, "tol");
    expect_fails(pts, {0, 3}, NAN, 35.0, "tol");
    expect_fails(pts, {0, 3}, 0.1, 0.0, "corner_angle");
    expect_fails(pts, {0, 3}, 0.1, 181.0, "corner_angle");
    expect_fails(pts, {0, 3, 3}, 0.1, 35.0, "ring_offsets");
    expect_fails(pts, {0, 2}, 0.1, 35.0, "ring_offsets");
    expect_fails(pts, {1, 3}, 0.1, 35.0, "ring_offsets");
    expect_fails({{0, 0}, {NAN, 0}, {1, 1}}, {0, 3}, 0.1, 35.0, "points");
    expect_fails({{0, 0}, {INFINITY, 0}, {1, 1}}, {0, 3}, 0.1, 35.0, "points");
}

TEST(CubicFit, FitErrorMeasuresVerticesAndEdgeMiddles) {
    // The straight cubic from (0, 0) to (3, 0), and points off it by known amounts.
    const Vec2 c[4] = {{0, 0}, {1, 0}, {2, 0}, {3, 0}};
    const std::vector<Vec2> q = {{0, 0}, {1, 0.2}, {2, 0}, {3, 0}};
    const std::vector<double> u = {0, 1 / 3.0, 2 / 3.0, 1};
    std::size_t worst = 99;
    EXPECT_NEAR(fit_error(c, q.data(), u.data(), 4, &worst), 0.2, 1e-15);
    EXPECT_EQ(worst, 1u);
}
