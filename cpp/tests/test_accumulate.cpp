#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "lianpu/accumulate.hpp"
#include "lianpu/errors.hpp"

using namespace lianpu;

TEST(Accumulate, WeightedSumScaledByBox) {
    // Two actions on a 2x2 lattice.
    std::vector<Vec2> D = {{0.1, 0},    {0, 0.2}, {0.3, 0.3}, {0, 0},
                           {-0.1, 0.1}, {0.5, 0}, {0, 0},     {0, -0.4}};
    const double alpha[4] = {1.0, 0.5, 0.0, 1.0};  // two frames
    std::vector<Vec2> dP(8);
    accumulate(D.data(), 2, 4, alpha, 2, Vec2(200, 100), 0.5, dP.data());
    for (int q = 0; q < 4; ++q) {
        const Vec2 f0 = 0.5 * (1.0 * D[q] + 0.5 * D[4 + q]) * Vec2(200, 100);
        const Vec2 f1 = 0.5 * D[4 + q] * Vec2(200, 100);
        EXPECT_NEAR(dP[q].x, f0.x, 1e-12);
        EXPECT_NEAR(dP[q].y, f0.y, 1e-12);
        EXPECT_NEAR(dP[4 + q].x, f1.x, 1e-12);
        EXPECT_NEAR(dP[4 + q].y, f1.y, 1e-12);
    }
}

TEST(Accumulate, RigEqualsAccumulateThenApply) {
    Lattice a(Box{0, 0, 10, 10}, 2, 2), b(Box{20, 0, 40, 10}, 3, 1);
    std::vector<Vec2> pa = {{1, 1}, {5, 5}, {9, 2}}, pb = {{25, 5}, {39, 9}};
    std::vector<Vec2> Da(2 * 9), Db(2 * 8);
    for (std::size_t q = 0; q < Da.size(); ++q) Da[q] = Vec2(0.01 * q, -0.02 * q);
    for (std::size_t q = 0; q < Db.size(); ++q) Db[q] = Vec2(-0.01 * q, 0.03);
    Rig rig(2);
    EXPECT_EQ(rig.add(BoundPoints(a, pa.data(), 3), Da), 0u);
    EXPECT_EQ(rig.add(BoundPoints(b, pb.data(), 2), Db), 3u);
    const double alpha[2] = {0.7, 0.2};
    std::vector<Vec2> out(5), dP(9), expect(3);
    rig.evaluate(alpha, 1, 0.8, out.data());
    accumulate(Da.data(), 2, 9, alpha, 1, Vec2(10, 10), 0.8, dP.data());
    a.deform(pa.data(), 3, dP.data(), 1, expect.data());
    // The Rig sums each action's point displacements, not the control points': the same
    // linear map, its sums in another order.
    for (int p = 0; p < 3; ++p) {
        EXPECT_NEAR(out[p].x, expect[p].x, 1e-13);
        EXPECT_NEAR(out[p].y, expect[p].y, 1e-13);
        EXPECT_NE(out[p], pa[p]);
    }
    std::vector<Vec2> dPb(8), expect_b(2);
    accumulate(Db.data(), 2, 8, alpha, 1, Vec2(20, 10), 0.8, dPb.data());
    b.deform(pb.data(), 2, dPb.data(), 1, expect_b.data());
    for (int p = 0; p < 2; ++p) {
        EXPECT_NEAR(out[3 + p].x, expect_b[p].x, 1e-13);
        EXPECT_NEAR(out[3 + p].y, expect_b[p].y, 1e-13);
    }
}

TEST(Accumulate, BoundDisplacementsAreWhereApplyMovesThePoints) {
    // A rational lattice, two frames, a point outside the box (it does not move).
    Lattice a(Box{0, 0, 10, 5}, 3, 2, std::vector<double>(12, 1.0));
    std::vector<double> w(12);
    for (int q = 0; q < 12; ++q) w[q] = 0.5 + 0.1 * q;
    Lattice r(Box{0, 0, 10, 5}, 3, 2, w);
    std::vector<Vec2> points = {{1, 1}, {9.5, 4}, {5, 2.5}, {11, 2}}, dP(2 * 12);
    for (int q = 0; q < 24; ++q) dP[q] = Vec2(0.3 * q - 2, 1.0 - 0.07 * q);
    for (const Lattice& lat : {a, r}) {
        BoundPoints bound(lat, points.data(), points.size());
        std::vector<Vec2> moved(8), by(8);
        bound.apply(dP.data(), 2, moved.data());
        bound.displacements(dP.data(), 2, by.data());
        for (int f = 0; f < 2; ++f)
            for (int p = 0; p < 4; ++p) {
                EXPECT_NEAR(points[p].x + by[4 * f + p].x, moved[4 * f + p].x, 1e-13);
                EXPECT_NEAR(points[p].y + by[4 * f + p].y, moved[4 * f + p].y, 1e-13);
            }
        EXPECT_EQ(by[3], Vec2(0.0)) << "outside the box";
        EXPECT_NE(by[0], Vec2(0.0));
    }
}

TEST(Accumulate, RigGivesUnmovedPointsBackExactly) {
    // A class no action moves, and points outside a moved class's box: bit for bit.
    Lattice a(Box{0, 0, 10, 10}, 3, 2);
    std::vector<Vec2> still = {{0.1, 0.3}, {7.7, 9.9}}, moved = {{5, 5}, {-3, 4}, {12, 5}};
    std::vector<Vec2> D(2 * a.count());
    Rig rig(2);
    rig.add(BoundPoints(a, still.data(), 2), D);
    for (int q = 0; q < a.count(); ++q) D[a.count() + q] = Vec2(0.01 * q, 0.02);
    rig.add(BoundPoints(a, moved.data(), 3), D);
    const double alpha[4] = {0.0, 0.0, 0.3, 0.9};  // two frames: at rest, then action 1
    std::vector<Vec2> out(2 * 5);
    rig.evaluate(alpha, 2, 1.0, out.data());
    for (int p = 0; p < 2; ++p) {
        EXPECT_EQ(out[p], still[p]);
        EXPECT_EQ(out[5 + p], still[p]);
    }
    for (int p = 0; p < 3; ++p) EXPECT_EQ(out[2 + p], moved[p]);
    EXPECT_NE(out[5 + 2], moved[0]);
    EXPECT_EQ(out[5 + 3], moved[1]);
    EXPECT_EQ(out[5 + 4], moved[2]);
}

TEST(Accumulate, RigRefusesDisplacementsThatOverflow) {
    Lattice a(Box{0, 0, 1e10, 1e10}, 1, 1);
    const Vec2 p(5, 5);
    Rig rig(1);
    // Finite relative displacements that overflow once times the box size.
    EXPECT_THROW(rig.add(BoundPoints(a, &p, 1), std::vector<Vec2>(4, Vec2(1e300, 0))), InputError);
    EXPECT_EQ(rig.size(), 0u);
    rig.add(BoundPoints(a, &p, 1), std::vector<Vec2>(4, Vec2(1e290, 0)));
    const double alpha = 1e300;
    Vec2 out;
    EXPECT_THROW(rig.evaluate(&alpha, 1, 1.0, &out), InputError);
}

TEST(Accumulate, FrozenRigRefusesAdd) {
    Lattice a(Box{0, 0, 10, 10}, 1, 1);
    const Vec2 p(5, 5);
    Rig rig(1);
    rig.add(BoundPoints(a, &p, 1), std::vector<Vec2>(4));
    rig.freeze();
    EXPECT_THROW(rig.add(BoundPoints(a, &p, 1), std::vector<Vec2>(4)), InputError);
    EXPECT_EQ(rig.size(), 1u);
}

// Many threads evaluating one frozen Rig, as the Python binding lets them, agree with one
// thread; `./dev sanitize` runs this under ThreadSanitizer too.
TEST(Accumulate, FrozenRigEvaluatesInManyThreads) {
    Rig rig(2);
    for (int c = 0; c < 3; ++c) {
        Lattice lat(Box{0, 0, 10.0 + c, 10}, 2 + c, 2);
        std::vector<Vec2> points(500), D(2 * lat.count());
        for (std::size_t p = 0; p < points.size(); ++p)
            points[p] = Vec2(0.02 * p, 0.019 * (points.size() - p));
        for (std::size_t q = 0; q < D.size(); ++q) D[q] = Vec2(0.01 * q, -0.002 * q);
        rig.add(BoundPoints(lat, points.data(), points.size()), D);
    }
    rig.freeze();
    const double alpha[6] = {0.7, 0.2, 0.1, 0.9, 1.0, 0.0};  // three frames
    std::vector<Vec2> want(3 * rig.size());
    rig.evaluate(alpha, 3, 0.8, want.data());
    std::vector<std::vector<Vec2>> got(4, std::vector<Vec2>(want.size()));
    std::vector<std::thread> threads;
    for (auto& out : got)
        threads.emplace_back([&] {
            for (int round = 0; round < 20; ++round) rig.evaluate(alpha, 3, 0.8, out.data());
        });
    for (auto& t : threads) t.join();
    for (const auto& out : got) EXPECT_EQ(out, want);
}
