// The FFD inner loop of Lattice::deform and BoundPoints::apply.
//
// Points go through in chunks of four, one vector register per quantity (GCC vector
// extensions: AVX2 in the x86-64-v3 clone, SSE2 pairs in the baseline one). Lattices of
// degree up to kFixedDegree per axis get code compiled for their exact degree, so that a
// chunk's whole basis stays in registers; larger ones share a generic path. With several
// frames, each chunk's basis is evaluated once and applied to every frame.
#pragma once

#include <cstddef>

#include "lianpu/lattice.hpp"

namespace lianpu::detail {

constexpr int kChunk = 4;
constexpr int kFixedDegree = 5;

// out[f * stride + p] = deformed points[p] under frame f of dPw (weighted displacements,
// w_ij dP_ij), or with `displacement` only how far they move (zero outside the box).
// Returns false when a coordinate is not finite (the output is then garbage).
bool deform_points(const Lattice& lat, const Vec2* points, std::size_t n, const Vec2* dPw,
                   std::size_t frames, Vec2* out, std::size_t stride, bool displacement = false);

}  // namespace lianpu::detail
