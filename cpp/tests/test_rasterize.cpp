#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "lianpu/errors.hpp"
#include "lianpu/rasterize.hpp"

using namespace lianpu;

namespace {

// One layer of fills, each fill a list of rings, rasterised at scale 1 with no offset.
struct Fill {
    std::vector<std::vector<Vec2>> rings;
    FillRule rule = FillRule::nonzero;
};

std::vector<float> coverage(const std::vector<Fill>& fills, int width, int height,
                            double scale = 1.0, Vec2 offset = {0, 0}) {
    std::vector<Vec2> points;
    std::vector<std::int64_t> rings{0}, fill_offsets{0}, layers{0, std::int64_t(fills.size())};
    std::vector<FillRule> rules;
    for (const Fill& f : fills) {
        for (const auto& r : f.rings) {
            points.insert(points.end(), r.begin(), r.end());
            rings.push_back(std::int64_t(points.size()));
        }
        fill_offsets.push_back(std::int64_t(rings.size() - 1));
        rules.push_back(f.rule);
    }
    const double colour[4] = {1, 1, 1, 1};
    RasterDrawing d;
    d.points = points.data();
    d.point_count = points.size();
    d.ring_offsets = rings.data();
    d.ring_count = rings.size() - 1;
    d.fill_offsets = fill_offsets.data();
    d.fill_rules = rules.data();
    d.fill_count = rules.size();
    d.layer_offsets = layers.data();
    d.colours = colour;
    d.layer_count = 1;
    std::vector<std::uint8_t> image(std::size_t(width) * height * 4);
    std::vector<float> cov(std::size_t(width) * height, 0.0f);
    RasterTarget t;
    t.scale = scale;
    t.offset = offset;
    t.width = width;
    t.height = height;
    t.image = image.data();
    t.coverage = cov.data();
    rasterize(d, t);
    return cov;
}

// The signed area of a polygon clipped to the axis-aligned box, by Sutherland-Hodgman: for
// a ring without self-overlap, the area of the ring inside the box (up to sign).
double clipped_area(std::vector<Vec2> poly, double x0, double y0, double x1, double y1) {
    const auto clip = [&](auto inside, auto cross) {
        std::vector<Vec2> out;
        for (std::size_t k = 0; k < poly.size(); ++k) {
            const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
            const bool ia = inside(a), ib = inside(b);
            if (ia) out.push_back(a);
            if (ia != ib) out.push_back(cross(a, b));
        }
        poly = out;
    };
    const auto at_x = [](double X) {
        return [X](Vec2 a, Vec2 b) { return Vec2(X, a.y + (b.y - a.y) * (X - a.x) / (b.x - a.x)); };
    };
    const auto at_y = [](double Y) {
        return [Y](Vec2 a, Vec2 b) { return Vec2(a.x + (b.x - a.x) * (Y - a.y) / (b.y - a.y), Y); };
    };
    clip([&](Vec2 p) { return p.x >= x0; }, at_x(x0));
    clip([&](Vec2 p) { return p.x <= x1; }, at_x(x1));
    clip([&](Vec2 p) { return p.y >= y0; }, at_y(y0));
    clip([&](Vec2 p) { return p.y <= y1; }, at_y(y1));
    double area = 0;
    for (std::size_t k = 0; k < poly.size(); ++k) {
        const Vec2 a = poly[k], b = poly[(k + 1) % poly.size()];
        area += a.x * b.y - a.y * b.x;
    }
    return 0.5 * area;
}

// Coverage by n x n point samples per pixel with the exact winding number at each.
std::vector<float> sampled(const std::vector<Fill>& fills, int width, int height, int n) {
    std::vector<float> cov(std::size_t(width) * height, 0.0f);
    for (int r = 0; r < height; ++r)
        for (int c = 0; c < width; ++c) {
            int in = 0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const double x = c + (i + 0.5) / n, y = r + (j + 0.5) / n;
                    bool any = false;
                    for (const Fill& f : fills) {
                        long long w = 0;
                        for (const auto& ring : f.rings)
                            for (std::size_t k = 0; k < ring.size(); ++k) {
                                const Vec2 a = ring[k], b = ring[(k + 1) % ring.size()];
                                if ((a.y <= y) == (b.y <= y)) continue;
                                const double xc = a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y);
                                if (xc < x) w += b.y > a.y ? 1 : -1;
                            }
                        any |= f.rule == FillRule::nonzero ? w != 0 : (w & 1) != 0;
                    }
                    in += any;
                }
            cov[std::size_t(r) * width + c] = float(in) / float(n * n);
        }
    return cov;
}

std::vector<Vec2> star(Vec2 centre, double radius, int points, int step, double turn = 0.1) {
    std::vector<Vec2> ring;
    for (int k = 0; k < points; ++k) {
        const double a = turn + 2 * M_PI * k * step / points;
        ring.push_back(centre + radius * Vec2(std::cos(a), std::sin(a)));
    }
    return ring;
}

double max_difference(const std::vector<float>& a, const std::vector<float>& b) {
    double worst = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
        worst = std::max(worst, double(std::abs(a[k] - b[k])));
    return worst;
}

}  // namespace

TEST(Rasterize, SquareHalfAPixelOffHasQuarterCorners) {
    const auto cov = coverage({{{{{0, 0}, {2, 0}, {2, 2}, {0, 2}}}}}, 3, 3, 1.0, {0.5, 0.5});
    const std::vector<float> want = {0.25f, 0.5f, 0.25f, 0.5f, 1.0f, 0.5f, 0.25f, 0.5f, 0.25f};
    for (std::size_t k = 0; k < want.size(); ++k) EXPECT_FLOAT_EQ(cov[k], want[k]) << k;
}

TEST(Rasterize, RandomSimplePolygonsMatchClippedArea) {
    // Star-shaped polygons (radius varying with angle) are simple: the exact area of each
    // pixel is the area of the polygon clipped to it.
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 30; ++trial) {
        const int n = 3 + int(u(rng) * 40);
        const Vec2 centre(8 + 4 * u(rng), 8 + 4 * u(rng));
        std::vector<Vec2> ring;
        for (int k = 0; k < n; ++k) {
            const double a = 2 * M_PI * (k + 0.8 * u(rng)) / n;
            ring.push_back(centre + (0.3 + 7 * u(rng)) * Vec2(std::cos(a), std::sin(a)));
        }
        if (trial % 2) std::reverse(ring.begin(), ring.end());  // either orientation
        const auto cov = coverage({{{ring}}}, 20, 20);
        for (int r = 0; r < 20; ++r)
            for (int c = 0; c < 20; ++c)
                EXPECT_NEAR(cov[r * 20 + c], std::abs(clipped_area(ring, c, r, c + 1, r + 1)), 1e-5)
                    << "trial " << trial << " pixel " << r << ", " << c;
    }
}

TEST(Rasterize, SelfIntersectingStarsUnderBothRules) {
    // A pentagram: its centre has winding 2 (nonzero: covered; evenodd: a hole); the
    // pixels where the points cross are computed exactly, so point sampling converges.
    for (FillRule rule : {FillRule::nonzero, FillRule::evenodd}) {
        const std::vector<Fill> fills = {{{star({6, 6}, 5.3, 5, 2)}, rule}};
        const auto cov = coverage(fills, 12, 12);
        EXPECT_LT(max_difference(cov, sampled(fills, 12, 12, 256)), 0.01);
    }
}

TEST(Rasterize, OverlappingFillsInOneLayerCoverTheirUnion) {
    // Two squares of opposite orientation overlapping inside pixels: the union, not the
    // sum of windings (which would cancel).
    const std::vector<Vec2> a = {{1.3, 1.3}, {5.6, 1.3}, {5.6, 5.6}, {1.3, 5.6}};
    const std::vector<Vec2> b = {{3.7, 3.2}, {3.7, 7.4}, {7.4, 7.4}, {7.4, 3.2}};
    const std::vector<Fill> fills = {{{a}, FillRule::nonzero}, {{b}, FillRule::nonzero}};
    EXPECT_LT(max_difference(coverage(fills, 9, 9), sampled(fills, 9, 9, 256)), 0.01);
    // One fill of both rings, nonzero: the overlap has winding 0, a hole.
    const std::vector<Fill> one = {{{a, b}, FillRule::nonzero}};
    EXPECT_LT(max_difference(coverage(one, 9, 9), sampled(one, 9, 9, 256)), 0.01);
}

TEST(Rasterize, HoleByOppositeWindingAndCoincidentEdges) {
    const std::vector<Vec2> outer = {{0.5, 0.5}, {7.5, 0.5}, {7.5, 7.5}, {0.5, 7.5}};
    const std::vector<Vec2> hole = {{2.25, 2.25}, {2.25, 5.75}, {5.75, 5.75}, {5.75, 2.25}};
    const auto cov = coverage({{{outer, hole}}}, 8, 8);
    double total = 0;
    for (float v : cov) total += v;
    EXPECT_NEAR(total, 49.0 - 3.5 * 3.5, 1e-4);
    // The same square twice, one reversed: every pixel winds to 0.
    auto reversed = outer;
    std::reverse(reversed.begin(), reversed.end());
    for (float v : coverage({{{outer, reversed}}}, 8, 8)) EXPECT_NEAR(v, 0.0f, 1e-6);
    // Twice the same way: winding 2, covered once.
    const auto twice = coverage({{{outer, outer}}}, 8, 8);
    EXPECT_FLOAT_EQ(twice[0], 0.25f);
    EXPECT_FLOAT_EQ(twice[9], 1.0f);
}

TEST(Rasterize, VerticesOnPixelCornersAndThinSlivers) {
    // A diamond through pixel corners, and a sliver a tenth of a pixel wide.
    const std::vector<Vec2> diamond = {{4, 0}, {8, 4}, {4, 8}, {0, 4}};
    const auto cov = coverage({{{diamond}}}, 8, 8);
    for (int r = 0; r < 8; ++r)
        for (int c = 0; c < 8; ++c)
            EXPECT_NEAR(cov[r * 8 + c], std::abs(clipped_area(diamond, c, r, c + 1, r + 1)), 1e-6);
    const std::vector<Vec2> sliver = {{0.2, 1.0}, {7.9, 6.3}, {7.9, 6.4}, {0.2, 1.1}};
    const auto s = coverage({{{sliver}}}, 8, 8);
    double total = 0;
    for (float v : s) total += v;
    EXPECT_NEAR(total, 7.7 * 0.1, 1e-5);
}

TEST(Rasterize, FarOutsideCoordinatesAreClipped) {
    // A triangle reaching 1e12 px beyond the image on three sides still covers it exactly.
    const std::vector<Vec2> huge = {{-1e12, -1e12}, {1e12, 5}, {-1e12, 1e12}};
    const auto cov = coverage({{{huge}}}, 10, 10);
    for (int r = 0; r < 10; ++r)
        for (int c = 0; c < 10; ++c)
            EXPECT_NEAR(cov[r * 10 + c], std::abs(clipped_area(huge, c, r, c + 1, r + 1)), 1e-4);
    // Wholly left of, right of, above and below the image: nothing.
    for (Vec2 shift : {Vec2(-50, 0), Vec2(50, 0), Vec2(0, -50), Vec2(0, 50)}) {
        std::vector<Vec2> ring = {{1, 1}, {9, 1}, {9, 9}, {1, 9}};
        for (Vec2& p : ring) p += shift;
        const auto out = coverage({{{ring}}}, 10, 10);
        // Left of the image it still crosses no row of it... except by winding, which
        // returns to 0 within the ring: nothing is painted anywhere.
        for (float v : out) EXPECT_EQ(v, 0.0f);
    }
}

TEST(Rasterize, RefusesNonFiniteAndBadOffsets) {
    std::vector<Vec2> points = {{0, 0}, {1, 0}, {std::nan(""), 1}};
    std::vector<std::int64_t> rings = {0, 3}, fills = {0, 1}, layers = {0, 1};
    const FillRule rule = FillRule::nonzero;
    const double colour[4] = {1, 0, 0, 1};
    std::vector<std::uint8_t> image(4 * 4);
    RasterDrawing d{points.data(), 3, rings.data(),  1,      fills.data(),
                    &rule,         1, layers.data(), colour, 1};
    RasterTarget t;
    t.width = 2;
    t.height = 2;
    t.image = image.data();
    const auto message = [&]() -> std::string {
        try {
            rasterize(d, t);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_EQ(message().rfind("points: point 2", 0), 0u) << message();
    points[2] = {0, 1};
    rings = {0, 4};
    EXPECT_EQ(message().rfind("ring_offsets: expected the last offset", 0), 0u) << message();
    rings = {0, 3};
    points[1] = {1e300, 0};
    EXPECT_NE(message().find("within"), std::string::npos) << message();
    points[1] = {1, 0};
    t.scale = std::numeric_limits<double>::infinity();
    EXPECT_EQ(message().rfind("scale:", 0), 0u) << message();
    t.scale = 1;
    EXPECT_EQ(message(), "");
}

TEST(Rasterize, ManyVerticesAndEmptyLayers) {
    // A circle of 1e6 vertices covers pi r^2 in all, and degenerate rings paint nothing.
    std::vector<Vec2> circle;
    const int n = 1000000;
    for (int k = 0; k < n; ++k)
        circle.push_back(Vec2(50, 50) +
                         40.0 * Vec2(std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n)));
    const auto cov = coverage({{{circle, {{3, 3}}, {{5, 5}, {6, 6}}, {}}}}, 100, 100);
    double total = 0;
    for (float v : cov) total += v;
    EXPECT_NEAR(total, M_PI * 1600, 1e-2);
    EXPECT_EQ(coverage({}, 4, 4), std::vector<float>(16, 0.0f));
}

TEST(Rasterize, DenseBoundaryInsideOnePixel) {
    // A 101-point star inside one pixel crosses itself thousands of times: more pieces than
    // the exact slab method takes, so the pixel is cut into uniform slabs instead.
    for (FillRule rule : {FillRule::nonzero, FillRule::evenodd}) {
        const std::vector<Fill> fills = {{{star({1.5, 1.5}, 0.45, 101, 50)}, rule}};
        const auto cov = coverage(fills, 3, 3);
        EXPECT_LT(max_difference(cov, sampled(fills, 3, 3, 512)), 0.01);
        EXPECT_GT(cov[4], 0.1f);
    }
}

TEST(Rasterize, VertexInTheCellLeftAtASlabsMidHeight) {
    // The left vertex (0.75, 1.5) lies in pixel (1, 0); its two edges cross into pixel
    // (1, 1) at heights 1.25 and 1.75 and leave it through its top and bottom, so that
    // pixel holds two passes of the boundary and is computed by slabs. The slab between
    // the crossings has its mid-height at the vertex, where the two pieces of the cell on
    // the left meet: both must count there (a lens of 马武's once lost 0.36 of a pixel).
    const std::vector<Vec2> ring = {{0.75, 1.5}, {1.25, 1.0}, {3, 1}, {3, 2}, {1.25, 2.0}};
    const auto cov = coverage({{{ring}}}, 4, 3);
    EXPECT_FLOAT_EQ(cov[1 * 4 + 1], 0.9375f);
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(cov[r * 4 + c], std::abs(clipped_area(ring, c, r, c + 1, r + 1)), 1e-6)
                << "pixel " << r << ", " << c;
}

TEST(Rasterize, BuffersKeptBetweenCallsChangeNothing) {
    // rasterize keeps its working buffers per thread for the next call: a drawing must come
    // out the same after a larger one (more layers' worth of spans, a taller image, pieces
    // left over) as on a thread that never rasterised anything.
    const std::vector<Fill> small = {{{star({6, 6}, 5.3, 5, 2)}, FillRule::evenodd}};
    const std::vector<Fill> large = {{{star({150, 90}, 80, 7, 3)}, FillRule::nonzero},
                                     {{star({120, 110}, 60, 11, 4)}, FillRule::evenodd}};
    std::vector<float> small_fresh, large_fresh;
    std::thread([&] { small_fresh = coverage(small, 12, 12); }).join();
    std::thread([&] { large_fresh = coverage(large, 300, 200); }).join();
    std::vector<float> small_after, large_after;
    std::thread([&] {
        coverage(large, 300, 200);
        small_after = coverage(small, 12, 12);
        large_after = coverage(large, 300, 200, 1.0, {0, 0});
    }).join();
    EXPECT_EQ(small_after, small_fresh);
    EXPECT_EQ(large_after, large_fresh);
}
