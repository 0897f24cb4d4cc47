#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "lianpu/bound.hpp"
#include "lianpu/errors.hpp"
#include "lianpu/lattice.hpp"

using namespace lianpu;

namespace {

struct Case {
    Lattice lattice;
    std::vector<Vec2> dP;
    std::vector<Vec2> points;
};

Case random_case(unsigned seed, int l, int m, bool weighted, double amplitude) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0), w(0.5, 2.0);
    std::normal_distribution<double> normal(0.0, 1.0);
    const Box box{-20.0, 10.0, 80.0, 70.0};
    std::vector<double> weights;
    if (weighted)
        for (int k = 0; k < (l + 1) * (m + 1); ++k) weights.push_back(w(rng));
    Lattice lat(box, l, m, weights);
    std::vector<Vec2> dP;
    for (int k = 0; k < lat.count(); ++k)
        dP.emplace_back(amplitude * normal(rng), amplitude * normal(rng));
    std::vector<Vec2> points;
    for (int p = 0; p < 300; ++p)  // some outside the box, most inside
        points.emplace_back(-30.0 + 120.0 * unit(rng), 0.0 + 80.0 * unit(rng));
    return {lat, dP, points};
}

}  // namespace

TEST(Lattice, ZeroDisplacementIsExactlyTheIdentity) {
    for (bool weighted : {false, true}) {
        Case c = random_case(1, 4, 3, weighted, 0.0);
        std::vector<Vec2> out(c.points.size());
        c.lattice.deform(c.points.data(), c.points.size(), c.dP.data(), 1, out.data());
        for (std::size_t p = 0; p < out.size(); ++p) EXPECT_EQ(out[p], c.points[p]);
    }
}

TEST(Lattice, OutsidePointsDoNotMoveAndBoundaryPointsDo) {
    Case c = random_case(2, 3, 3, true, 3.0);
    const Box& b = c.lattice.box();
    std::vector<Vec2> pts{{b.x0 - 1e-9, 30.0}, {b.x1 + 1.0, 30.0}, {10.0, b.y1 + 5.0},
                          {b.x0, 40.0},        {b.x1, b.y1},       {20.0, b.y0}};
    std::vector<Vec2> out(pts.size());
    c.lattice.deform(pts.data(), pts.size(), c.dP.data(), 1, out.data());
    for (int p = 0; p < 3; ++p) EXPECT_EQ(out[p], pts[p]);
    for (int p = 3; p < 6; ++p) EXPECT_NE(out[p], pts[p]);
}

TEST(Lattice, AffineDisplacementGivesTheAffineMap) {
    Lattice lat(Box{0, 0, 40, 30}, 5, 4);
    const double a = 0.1, bb = -0.2, cc = 0.05, d = 0.15;
    std::vector<Vec2> dP;
    for (int i = 0; i <= 5; ++i)
        for (int j = 0; j <= 4; ++j) {
            const Vec2 p = lat.rest_point(i, j);
            dP.emplace_back(a * p.x + bb * p.y + 3.0, cc * p.x + d * p.y - 1.0);
        }
    std::vector<Vec2> pts{{1, 2}, {20, 15}, {39, 29}, {0, 30}}, out(4);
    lat.deform(pts.data(), 4, dP.data(), 1, out.data());
    for (int p = 0; p < 4; ++p) {
        EXPECT_NEAR(out[p].x, pts[p].x + a * pts[p].x + bb * pts[p].y + 3.0, 1e-12);
        EXPECT_NEAR(out[p].y, pts[p].y + cc * pts[p].x + d * pts[p].y - 1.0, 1e-12);
    }
}

TEST(Lattice, BoundApplyEqualsDeformBitForBit) {
    // Fixed-degree kernels (<= 5) and the generic path (6, 7), plain and rational.
    for (auto [l, m] : {std::pair{3, 2}, {5, 5}, {6, 5}, {7, 3}})
        for (bool weighted : {false, true}) {
            Case c = random_case(3, l, m, weighted, 2.0);
            BoundPoints bound(c.lattice, c.points.data(), c.points.size());
            std::vector<Vec2> a(c.points.size()), b(c.points.size());
            c.lattice.deform(c.points.data(), c.points.size(), c.dP.data(), 1, a.data());
            bound.apply(c.dP.data(), 1, b.data());
            EXPECT_EQ(a, b);
            for (std::size_t p = 0; p < a.size(); ++p)
                if (!c.lattice.box().contains(c.points[p])) EXPECT_EQ(b[p], c.points[p]);
        }
}

TEST(Lattice, WeightsMatrixReproducesDeform) {
    Case c = random_case(4, 3, 2, true, 2.0);
    const std::size_t n = c.points.size();
    const int k = c.lattice.count();
    std::vector<double> R(n * k);
    std::vector<Vec2> out(n);
    c.lattice.weights_matrix(c.points.data(), n, R.data());
    c.lattice.deform(c.points.data(), n, c.dP.data(), 1, out.data());
    for (std::size_t p = 0; p < n; ++p) {
        Vec2 v = c.points[p];
        for (int q = 0; q < k; ++q) v += R[p * k + q] * c.dP[q];
        EXPECT_NEAR(v.x, out[p].x, 1e-12 * 100);
        EXPECT_NEAR(v.y, out[p].y, 1e-12 * 100);
    }
}

TEST(Lattice, JacobianMatchesFiniteDifferences) {
    Case c = random_case(5, 4, 4, true, 2.0);
    const double h = 1e-5;
    for (const Vec2 p : {Vec2(10, 30), Vec2(50, 60), Vec2(-5, 20)}) {
        double det;
        c.lattice.jacobian_det(&p, 1, c.dP.data(), &det);
        Vec2 q[4] = {p + Vec2(h, 0), p - Vec2(h, 0), p + Vec2(0, h), p - Vec2(0, h)}, o[4];
        c.lattice.deform(q, 4, c.dP.data(), 1, o);
        const Vec2 dx = (o[0] - o[1]) / (2 * h), dy = (o[2] - o[3]) / (2 * h);
        EXPECT_NEAR(det, dx.x * dy.y - dx.y * dy.x, 1e-6);
    }
    const Vec2 outside(500, 500);
    double det;
    c.lattice.jacobian_det(&outside, 1, c.dP.data(), &det);
    EXPECT_EQ(det, 1.0);
}

TEST(Lattice, InvertUndoesDeform) {
    Lattice lat(Box{0, 0, 100, 80}, 3, 3, {1, 1, 1, 1, 1, 2, 0.7, 1, 1, 1.5, 0.8, 1, 1, 1, 1, 1});
    std::vector<Vec2> dP(16, Vec2(0.0));
    dP[5] = Vec2(8, -6);
    dP[10] = Vec2(-5, 7);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> x(0, 100), y(0, 80);
    std::vector<Vec2> pts, img(200), back(200);
    for (int p = 0; p < 200; ++p) pts.emplace_back(x(rng), y(rng));
    lat.deform(pts.data(), 200, dP.data(), 1, img.data());
    std::vector<InverseStatus> st(200);
    lat.invert(img.data(), 200, dP.data(), back.data(), st.data());
    for (int p = 0; p < 200; ++p) {
        EXPECT_EQ(st[p], InverseStatus::inside);
        EXPECT_NEAR(back[p].x, pts[p].x, 1e-9);
        EXPECT_NEAR(back[p].y, pts[p].y, 1e-9);
    }
}

TEST(Lattice, BadInputThrowsInputError) {
    EXPECT_THROW(Lattice(Box{0, 0, 0, 1}, 3, 3), InputError);
    EXPECT_THROW(Lattice(Box{0, 0, 1, 1}, 0, 3), InputError);
    EXPECT_THROW(Lattice(Box{0, 0, 1, 1}, 3, 13), InputError);
    EXPECT_THROW(Lattice(Box{0, 0, 1, 1}, 1, 1, {1, 1, -1, 1}), InputError);
    EXPECT_THROW(Lattice(Box{0, 0, 1, 1}, 1, 1, {1, 1, 1}), InputError);
    Lattice lat(Box{0, 0, 1, 1}, 1, 1);
    std::vector<Vec2> dP(4, Vec2(0.0)), out(1);
    const Vec2 nan_point(std::nan(""), 0.0);
    EXPECT_THROW(lat.deform(&nan_point, 1, dP.data(), 1, out.data()), InputError);
    dP[2].y = INFINITY;
    const Vec2 p(0.5, 0.5);
    EXPECT_THROW(lat.deform(&p, 1, dP.data(), 1, out.data()), InputError);
}
