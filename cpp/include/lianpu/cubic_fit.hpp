// Closed polylines re-fitted as closed chains of cubic Bézier segments within a tolerance.
//
// Contract. For each closed ring of points (the closing edge implicit), the output chain of
// cubics is within `tol` of the ring's polyline in the Hausdorff sense, as measured by the
// kernel: every vertex lies within `tol` of the cubic fitted through it (at its fitted
// parameter), and the cubic at the midpoint parameter of every edge lies within `tol` of
// that edge or a neighbouring one. Dense input makes this the Hausdorff distance (the points
// of the deformed makeup lie within the rig's tolerance of the exact curve and within a few
// tenths of a unit of each other).
//
// Joins. Where the polyline turns by more than `corner_angle` degrees at a vertex, the
// vertex is a corner: a segment ends there, with one-sided tangents. Every other join is
// G1: the two segments share the tangent direction estimated from the data there (Bessel's
// three-point tangent).
//
// Method. One cubic per piece as in Schneider's fit ("An algorithm for automatically
// fitting digitized curves", Graphics Gems, 1990): the end tangents fixed, the two handle
// lengths by least squares at chord-length parameters; then Newton steps of the parameters
// towards the closest points, each followed by a refit that minimises the distances along
// the normals (tangent distance minimisation, Wang, Pottmann & Liu 2006), which converges
// in a step or two where Schneider's alternation creeps. The pieces are chosen greedily:
// from each run's start, the longest piece that fits (grown from the previous piece's
// length, then bisected), which gives near the fewest segments. A run of collinear points
// (within 1e-9 of the coordinates' size) is a straight segment, its handles at a third of
// the chord from each end, as an SVG `L` reads.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "vec2.hpp"

namespace lianpu {

struct CubicFit {
    std::vector<Vec2> ctrl;                 // 4 control points per segment, ring after ring
    std::vector<std::int64_t> ring_starts;  // ring r has segments ring_starts[r]..[r + 1]
};

// points holds the `count` vertices of the rings one ring after another; ring r is
// points[ring_offsets[r] .. ring_offsets[r + 1]). Each ring needs at least one point; a
// ring whose last point repeats its first drops the repeat, and consecutive equal points
// count once. A ring of one point gives one segment of four equal points, a ring of two
// gives the two straight segments there and back. Throws InputError on empty rings,
// offsets other than 0 .. count in order, non-finite points, tol not a finite number > 0,
// corner_angle outside (0, 180].
CubicFit fit_cubics(const Vec2* points, std::size_t count, const std::int64_t* ring_offsets,
                    std::size_t rings, double tol, double corner_angle);

// The distance measure of the contract, for one cubic c[0..3] fitted through the points
// q[0..n-1] at the parameters u[0..n-1]: the largest vertex gap |c(u_i) - q_i| and edge
// gap (c at the midpoint parameter of edge i, to edges i-1, i, i+1). `worst` gets the index
// of the vertex where the largest gap is (an edge's nearer end). The measure stops at the
// first vertex where it exceeds give_up, returning what it has seen (more than give_up).
double fit_error(const Vec2* c, const Vec2* q, const double* u, std::size_t n, std::size_t* worst,
                 double give_up = INFINITY);

}  // namespace lianpu
