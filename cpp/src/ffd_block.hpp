// The FFD inner loops shared by Lattice::deform, Lattice::weights_matrix and BoundPoints.
//
// Points go through in chunks of four, one vector register per quantity (GCC vector
// extensions: AVX2 in the x86-64-v3 clone, SSE2 pairs in the baseline one). Lattices of
// degree up to kFixedDegree per axis get code compiled for their exact degree, so that a
// chunk's whole basis stays in registers; larger ones share a generic path. The bound and
// unbound paths run the same arithmetic in the same order (up to the compiler's choice of
// fused multiply-adds).
#pragma once

#include <cstddef>

#include "lianpu/lattice.hpp"

namespace lianpu::detail {

constexpr int kChunk = 4;
constexpr int kFixedDegree = 5;

// Doubles of bound basis per chunk of kChunk points: (l+1) rows of B_i^l(s) * inside / den,
// then (m+1) rows of B_j^m(t), each kChunk wide.
inline std::size_t chunk_doubles(const Lattice& lat) {
    return static_cast<std::size_t>(lat.l() + lat.m() + 2) * kChunk;
}
inline std::size_t chunks(std::size_t n) { return (n + kChunk - 1) / kChunk; }

// out[f * stride + p] = deformed points[p] under frame f of dPw (weighted displacements,
// w_ij dP_ij). Returns false when a coordinate is not finite (the output is then garbage).
bool deform_points(const Lattice& lat, const Vec2* points, std::size_t n, const Vec2* dPw,
                   std::size_t frames, Vec2* out, std::size_t stride);

// Fills basis with chunks(n) * chunk_doubles(lat) doubles. Returns false when a coordinate
// is not finite.
bool bind_points(const Lattice& lat, const Vec2* points, std::size_t n, double* basis);

// The bound counterpart of deform_points.
void apply_bound(const Lattice& lat, const double* basis, const Vec2* points, std::size_t n,
                 const Vec2* dPw, std::size_t frames, Vec2* out, std::size_t stride);

}  // namespace lianpu::detail
