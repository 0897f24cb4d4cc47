// Lattice::inverse_map: the backward map of an FFD over a whole pixel grid, for cv2.remap.
//
// Solving Newton at every pixel is exact but slow (about 10^6 solves for 1024^2). The
// inverse G of the map is smooth wherever the lattice does not fold, so we solve it exactly
// on a coarse node grid only, where Newton also gives its derivatives for free
// (J_G = J_F^-1), and fill the cells with bicubic Hermite patches (cross derivatives by
// central differences). Each cell is checked against an exact solve at its centre; while a
// check fails the grid is refined, and cells that still fail, or touch a node where Newton
// failed or the lattice folds, are solved exactly pixel by pixel.
//
// The patches interpolate the *extended* inverse (the rational polynomial map continued
// beyond the box), which stays smooth across the box edge; each pixel is then classified
// exactly as Lattice::invert would: a source inside the box wins, otherwise a target
// outside the box maps to itself, otherwise there is no pre-image.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/mat2x2.hpp>
#include <glm/matrix.hpp>

#include "jacobian.hpp"
#include "lianpu/errors.hpp"
#include "lianpu/lattice.hpp"

namespace lianpu {

namespace {

struct Node {
    Vec2 u;           // source - target, in pixels
    Vec2 u_c, u_r;    // derivatives of u along columns and rows (pixels per pixel)
    Vec2 source;      // canvas units
    bool ok = false;  // Newton converged and the lattice does not fold there
};

// Cubic Hermite basis on [0, 1]: value at 0, value at 1, slope at 0, slope at 1.
struct Hermite {
    double h00, h01, h10, h11;
    explicit Hermite(double u) {
        const double u2 = u * u, u3 = u2 * u;
        h00 = 2 * u3 - 3 * u2 + 1;
        h01 = -2 * u3 + 3 * u2;
        h10 = u3 - 2 * u2 + u;
        h11 = u3 - u2;
    }
    Vec2 operator()(Vec2 f0, Vec2 f1, Vec2 d0, Vec2 d1) const {
        return h00 * f0 + h01 * f1 + h10 * d0 + h11 * d1;
    }
};

// A cell's bicubic patch restricted to one row: u(c) = h00 e0 + h01 e1 + h10 s0 + h11 s1
// with the Hermite basis in the column fraction.
struct RowPatch {
    Vec2 e0, e1, s0, s1;  // values and column slopes (times the step) at the cell's sides
    Vec2 at(const Hermite& h) const { return h(e0, e1, s0, s1); }
};

struct Grid {
    int step;    // node spacing in pixels
    int nc, nr;  // nodes per row / column
    std::vector<Node> nodes;
    std::vector<Vec2> twist;  // d2u / dc dr per node
    const Node& at(int a, int b) const { return nodes[b * nc + a]; }
    const Vec2& twist_at(int a, int b) const { return twist[b * nc + a]; }
    bool cell_ok(int a, int b) const {
        return at(a, b).ok && at(a + 1, b).ok && at(a, b + 1).ok && at(a + 1, b + 1).ok;
    }
    // The patch of cell (a, b) along the row at fraction hv between its node rows.
    RowPatch row_patch(int a, int b, const Hermite& hv) const {
        const double h = step, h2 = h * h;
        const Node &n00 = at(a, b), &n10 = at(a + 1, b), &n01 = at(a, b + 1),
                   &n11 = at(a + 1, b + 1);
        return {hv(n00.u, n01.u, h * n00.u_r, h * n01.u_r),
                hv(n10.u, n11.u, h * n10.u_r, h * n11.u_r),
                hv(h * n00.u_c, h * n01.u_c, h2 * twist_at(a, b), h2 * twist_at(a, b + 1)),
                hv(h * n10.u_c, h * n11.u_c, h2 * twist_at(a + 1, b), h2 * twist_at(a + 1, b + 1))};
    }
};

}  // namespace

void Lattice::inverse_map(int rows, int cols, const Vec2* dP, Box rect, double tol, float* map_x,
                          float* map_y, InverseStatus* status, float missing) const {
    if (rows < 1 || cols < 1)
        fail("shape", "expected a positive (rows, cols), got (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + ")");
    if (!(rect.x1 > rect.x0) || !(rect.y1 > rect.y0) ||
        !(std::isfinite(rect.x0) && std::isfinite(rect.x1) && std::isfinite(rect.y0) &&
          std::isfinite(rect.y1)))
        fail("rect", "expected a finite (x0, y0, x1, y1) with x1 > x0 and y1 > y0");
    if (!(tol > 0.0) || !std::isfinite(tol))
        fail("tol", "expected a positive finite tolerance in pixels, got " + repr(tol));
    check_displacements(*this, dP, 1, "dP");
    const auto dPw = weighted(dP);
    const double sx = rect.width() / cols, sy = rect.height() / rows;
    const auto canvas = [&](double c, double r) {
        return Vec2(rect.x0 + (c + 0.5) * sx, rect.y0 + (r + 0.5) * sy);
    };
    const auto pixel = [&](Vec2 p) {
        return Vec2((p.x - rect.x0) / sx - 0.5, (p.y - rect.y0) / sy - 0.5);
    };
    const double slack = box_slack();

    // Only the region that the box or its deformed control hull covers (the convex-hull
    // property bounds F(box)) can differ from the identity.
    Vec2 lo(box_.x0, box_.y0), hi(box_.x1, box_.y1);
    for (int i = 0; i <= l_; ++i)
        for (int j = 0; j <= m_; ++j) {
            const Vec2 p = rest_point(i, j) + dP[i * (m_ + 1) + j];
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    const Vec2 plo = pixel(lo), phi = pixel(hi);
    // Clamped in double before the cast: a displacement far off the image puts pixel
    // coordinates beyond the range of int, and that conversion is undefined behaviour.
    const auto clamp = [](double v, int lo, int hi) {
        return static_cast<int>(std::clamp(v, double(lo), double(hi)));
    };
    const int c0 = clamp(std::floor(plo.x) - 1.0, 0, cols);
    const int r0 = clamp(std::floor(plo.y) - 1.0, 0, rows);
    const int c1 = clamp(std::ceil(phi.x) + 1.0, -1, cols - 1);
    const int r1 = clamp(std::ceil(phi.y) + 1.0, -1, rows - 1);
    // The identity outside the region (all of the image if the region lies off it).
    const bool off_image = c0 > c1 || r0 > r1;
    for (int r = 0; r < rows; ++r) {
        const bool band = !off_image && r >= r0 && r <= r1;
        for (int c = 0; c < cols; ++c) {
            if (band && c == c0) c = c1 + 1;  // the region is filled below
            if (c >= cols) break;
            const std::size_t q = static_cast<std::size_t>(r) * cols + c;
            map_x[q] = static_cast<float>(c);
            map_y[q] = static_cast<float>(r);
            if (status) status[q] = InverseStatus::outside;
        }
    }
    if (off_image) return;

    // The exact extended inverse at pixel (c, r), seeded at `seed` (canvas units).
    const auto solve = [&](double c, double r, Vec2 seed, Node& node) {
        const Vec2 y = canvas(c, r);
        Vec2 x = seed;
        bool ok = newton(y, x, dPw.data());
        if (!ok) {
            x = y - (map_point(y, dPw.data()) - y);
            ok = newton(y, x, dPw.data());
        }
        node.ok = false;
        if (!ok) return;
        const glm::dmat2 J = detail::jacobian(field_at(x, dPw.data()), box_);
        if (!(glm::determinant(J) > 0.0)) return;
        const glm::dmat2 G = glm::inverse(J);  // dG/dy, canvas per canvas
        node.source = x;
        node.u = pixel(x) - Vec2(c, r);
        // Column derivative of the source pixel: (1/sx) dG/dX * sx, etc.
        node.u_c = Vec2(G[0][0] - 1.0, G[0][1] * sx / sy);
        node.u_r = Vec2(G[1][0] * sy / sx, G[1][1] - 1.0);
        node.ok = true;
    };

    const int span = std::max(c1 - c0, r1 - r0);
    int step = 1;
    while (step < 32 && step * 2 <= span) step *= 2;
    std::vector<char> bad_cell;
    Grid g;
    for (;; step /= 2) {
        g.step = step;
        g.nc = (c1 - c0 + step - 1) / step + 1;
        g.nr = (r1 - r0 + step - 1) / step + 1;
        g.nodes.assign(static_cast<std::size_t>(g.nc) * g.nr, Node{});
        Vec2 seed = canvas(c0, r0);
        seed = seed - (map_point(seed, dPw.data()) - seed);
        for (int b = 0; b < g.nr; ++b) {
            for (int a = 0; a < g.nc; ++a) {
                Node& node = g.nodes[b * g.nc + a];
                // Seed from the neighbour already solved: one or two Newton steps suffice.
                const Node* near = a > 0 ? &g.at(a - 1, b) : b > 0 ? &g.at(a, b - 1) : nullptr;
                if (near && near->ok) seed = near->source;
                solve(c0 + a * step, r0 + b * step, seed, node);
            }
        }
        g.twist.assign(g.nodes.size(), Vec2(0.0));
        for (int b = 0; b < g.nr; ++b)
            for (int a = 0; a < g.nc; ++a) {
                const int a0 = std::max(a - 1, 0), a1 = std::min(a + 1, g.nc - 1);
                const int b0 = std::max(b - 1, 0), b1 = std::min(b + 1, g.nr - 1);
                const Node &l = g.at(a0, b), &r = g.at(a1, b), &u = g.at(a, b0), &d = g.at(a, b1);
                if (!(l.ok && r.ok && u.ok && d.ok) || a1 == a0 || b1 == b0) continue;
                // Average of the two central differences of the first derivatives.
                g.twist[b * g.nc + a] = 0.5 * ((r.u_r - l.u_r) / double((a1 - a0) * step) +
                                               (d.u_c - u.u_c) / double((b1 - b0) * step));
            }
        // Check each cell at its centre against an exact solve.
        const int cells_c = g.nc - 1, cells_r = g.nr - 1;
        bad_cell.assign(static_cast<std::size_t>(std::max(cells_c, 1)) * std::max(cells_r, 1), 0);
        bool refine = false;
        for (int b = 0; b < cells_r; ++b)
            for (int a = 0; a < cells_c; ++a) {
                char& bad = bad_cell[b * cells_c + a];
                if (!g.cell_ok(a, b)) {
                    bad = 1;
                    continue;
                }
                const Vec2 interp = g.row_patch(a, b, Hermite(0.5)).at(Hermite(0.5));
                const double cc = c0 + (a + 0.5) * step, rr = r0 + (b + 0.5) * step;
                Node exact;
                solve(cc, rr, g.at(a, b).source, exact);
                if (!exact.ok) {
                    bad = 1;
                } else if (glm::length(interp - exact.u) > tol) {
                    bad = 1;
                    refine = true;
                }
            }
        if (!refine || step <= 2) break;
    }

    // Fill the region row by row: patch values into a row buffer, then classify every pixel
    // without branches, as Lattice::invert would (a source inside the box wins; else a
    // target outside the box maps to itself; else nothing maps there).
    const int cells_c = g.nc - 1, cells_r = g.nr - 1;
    const bool single = cells_c == 0 || cells_r == 0;
    std::vector<Hermite> hu;
    for (int k = 0; k <= step; ++k) hu.emplace_back(double(k) / step);
    // The box in pixel coordinates (with the same slack as invert), for sources and targets.
    const double bx0 = (box_.x0 - slack - rect.x0) / sx - 0.5,
                 bx1 = (box_.x1 + slack - rect.x0) / sx - 0.5;
    const double by0 = (box_.y0 - slack - rect.y0) / sy - 0.5,
                 by1 = (box_.y1 + slack - rect.y0) / sy - 0.5;
    const int width = c1 - c0 + 1;
    std::vector<double> ux(width), uy(width);
    std::vector<unsigned char> target_out(width);
    for (int c = c0; c <= c1; ++c) {
        const double x = rect.x0 + (c + 0.5) * sx;
        target_out[c - c0] = !(x >= box_.x0 && x <= box_.x1);
    }
    for (int r = r0; r <= r1; ++r) {
        const int b = std::min((r - r0) / step, std::max(cells_r - 1, 0));
        const Hermite hv(double(r - r0 - b * step) / step);
        const double y = rect.y0 + (r + 0.5) * sy;
        const bool row_out = !(y >= box_.y0 && y <= box_.y1);
        std::vector<int> bad_columns;
        for (int a = 0; a * step + c0 <= c1; ++a) {
            const int ca = std::min(a, std::max(cells_c - 1, 0));
            const int cs = c0 + a * step, ce = std::min(c1, cs + step - 1);
            if (single || bad_cell[b * cells_c + ca]) {
                for (int c = cs; c <= ce; ++c) bad_columns.push_back(c);
                continue;
            }
            const RowPatch patch = g.row_patch(ca, b, hv);
            const Hermite* h = hu.data() + (cs - (c0 + ca * step));
            for (int c = cs; c <= ce; ++c, ++h) {
                const Vec2 u = patch.at(*h);
                ux[c - c0] = c + u.x;
                uy[c - c0] = r + u.y;
            }
        }
        float* mx = map_x + static_cast<std::size_t>(r) * cols + c0;
        float* my = map_y + static_cast<std::size_t>(r) * cols + c0;
        InverseStatus* st = status ? status + static_cast<std::size_t>(r) * cols + c0 : nullptr;
        for (int k = 0; k < width; ++k) {
            const bool src_in = ux[k] >= bx0 && ux[k] <= bx1 && uy[k] >= by0 && uy[k] <= by1;
            const bool y_out = row_out || target_out[k];
            if (st)
                st[k] = src_in ? (y_out ? InverseStatus::overlap : InverseStatus::inside)
                               : (y_out ? InverseStatus::outside : InverseStatus::no_preimage);
            mx[k] = static_cast<float>(src_in ? ux[k] : y_out ? double(c0 + k) : double(missing));
            my[k] = static_cast<float>(src_in ? uy[k] : y_out ? double(r) : double(missing));
        }
        // Cells that failed their checks: exact solves, pixel by pixel.
        for (int c : bad_columns) {
            const std::size_t q = static_cast<std::size_t>(r) * cols + c;
            const Vec2 target = canvas(c, r);
            Vec2 x;
            InverseStatus st1;
            invert(&target, 1, dP, &x, &st1);
            if (status) status[q] = st1;
            const Vec2 pix = st1 == InverseStatus::no_preimage ? Vec2(missing) : pixel(x);
            map_x[q] = static_cast<float>(pix.x);
            map_y[q] = static_cast<float>(pix.y);
        }
    }
}

}  // namespace lianpu
