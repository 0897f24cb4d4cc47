// Block kernels shared by Lattice::deform and BoundPoints: the points are processed 64 at a
// time in structure-of-arrays form so that every inner loop runs over the block and
// vectorises, whatever the lattice degree.
#pragma once

#include "lianpu/lattice.hpp"
#include "lianpu/simd.hpp"

namespace lianpu::detail {

constexpr int kBlock = 64;

// The basis of one block: bs[i * kBlock + k] = B_i^l(s_k) * inside_k / den_k and
// bt[j * kBlock + k] = B_j^m(t_k), so that the displacement of point k is
// sum_i bs_i sum_j bt_j (w_ij dP_ij). Outside points get bs = 0, hence exactly no motion.
// Returns false when a coordinate is not finite.
bool block_basis(const Lattice& lat, const Vec2* points, int count, double* bs, double* bt);

// out[k] = points[k] + sum_i bs_i sum_j bt_j dPw_ij for one block and one frame.
void block_apply(int l, int m, const double* bs, const double* bt, const Vec2* points,
                 int count, const Vec2* dPw, Vec2* out);

// Both are out of line and runtime-dispatched, and Lattice::deform and BoundPoints call the
// same two, so that bound and unbound results agree bit for bit.
}  // namespace lianpu::detail
