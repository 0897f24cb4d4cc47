#include "lianpu/accumulate.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"
#include "lianpu/simd.hpp"
#include "vec4.hpp"

namespace lianpu {

namespace {

using detail::V4, detail::splat4, detail::load4, detail::store4, detail::all_zero4;

// Output doubles kept in registers while every action of a frame is added to them: eight
// vectors of four, so that each action's row is read in runs of 256 bytes.
constexpr std::size_t kTile = 32;
// From this many frames on, a tile's rows of D are first copied next to each other: rows
// width apart in memory fall into the same few sets of the L1 cache, which holds only a
// few of them at once, so that every frame would read them again from L2.
constexpr std::size_t kPackFrames = 4;

// The actions with a nonzero intensity, frame by frame: skipping the idle ones (most of
// them, in most frames of real expressions) skips their rows of D entirely.
struct Active {
    std::vector<std::size_t> start;  // frame f's actions are index[start[f] .. start[f + 1])
    std::vector<std::size_t> index;
    std::vector<double> weight;
    std::vector<unsigned char> ever;  // per action: nonzero in some frame

    Active() = default;
    Active(const double* alpha, std::size_t frames, std::size_t aus) {
        fill(alpha, frames, aus, nullptr, aus);
    }
    // Actions 0..count of alpha (frames x width), action j at column columns[j] (at j when
    // columns is null). Refilling keeps the buffers: a Rig refills one per class.
    void fill(const double* alpha, std::size_t frames, std::size_t width,
              const std::size_t* columns, std::size_t count) {
        start.clear(), index.clear(), weight.clear();
        ever.assign(count, 0);
        start.push_back(0);
        for (std::size_t f = 0; f < frames; ++f) {
            for (std::size_t j = 0; j < count; ++j) {
                const double v = alpha[f * width + (columns ? columns[j] : j)];
                if (v != 0.0) {
                    index.push_back(j);
                    weight.push_back(v);
                    ever[j] = 1;
                }
            }
            start.push_back(index.size());
        }
    }
};

// Adds the active actions of frame f to N vectors of the output at q (rows of D `stride`
// apart from `rows`), stores them scaled (plus `base` at q, if given), and returns their
// sum times 0: NaN exactly when one of them is not finite.
template <int N>
LIANPU_INLINE V4 tile(const double* rows, std::size_t stride, const Active& active, std::size_t f,
                      V4 sv, const double* base, double* out) {
    V4 sum[N];
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) sum[i] = splat4(0.0);
    for (std::size_t k = active.start[f]; k < active.start[f + 1]; ++k) {
        const double* r = rows + active.index[k] * stride;
        const double w = active.weight[k];
#pragma GCC unroll 8
        for (int i = 0; i < N; ++i) sum[i] += w * load4(r + 4 * i);
    }
    V4 all = splat4(0.0);
#pragma GCC unroll 8
    for (int i = 0; i < N; ++i) {
        store4(out + 4 * i, base ? load4(base + 4 * i) + sum[i] * sv : sum[i] * sv);
        all += sum[i];
    }
    return all * 0.0;
}

// dP[f] = base + scale (*) sum over the active actions of frame f of weight * D[action],
// with scale = gain * box_size, for every frame; frame f's doubles start at
// dP + f * out_stride, and a null base adds nothing. Tile by tile of the output, frame
// after frame within a tile, so that a tile's rows of D (at most aus * 256 bytes) are read
// from memory once and from the L1 cache for every further frame. Returns false when a
// result is not finite, which a non-finite value in an active row of D makes sure of
// (w * inf and w * NaN are not finite for w != 0), and so does an overflow.
LIANPU_HOT bool weighted_sum(const double* d, std::size_t aus, std::size_t width,
                             const Active& active, std::size_t frames, Vec2 scale,
                             const double* base, double* dP, std::size_t out_stride) {
    const V4 sv = V4{scale.x, scale.y, scale.x, scale.y};  // rows are x, y, x, y, ...
    V4 poison = splat4(0.0);  // x * 0 is NaN exactly when x is not finite
    const bool pack = frames >= kPackFrames;
    std::vector<double> packed(pack ? aus * kTile : 0);
    const auto at = [base](std::size_t q) { return base ? base + q : nullptr; };
    std::size_t q = 0;
    for (; q + kTile <= width; q += kTile) {
        const double* rows = d + q;
        std::size_t stride = width;
        if (pack) {
            for (std::size_t a = 0; a < aus; ++a)
                if (active.ever[a])
                    std::copy(d + a * width + q, d + a * width + q + kTile, &packed[a * kTile]);
            rows = packed.data(), stride = kTile;
        }
        for (std::size_t f = 0; f < frames; ++f)
            poison += tile<kTile / 4>(rows, stride, active, f, sv, at(q), dP + f * out_stride + q);
    }
    // The rest, fewer than kTile doubles: whole vectors, then one x, y pair (width is even).
    const std::size_t vectors = (width - q) / 4;
    for (std::size_t f = 0; f < frames; ++f) {
        double* out = dP + f * out_stride + q;
        const double* b = at(q);
        switch (vectors) {
            case 7: poison += tile<7>(d + q, width, active, f, sv, b, out); break;
            case 6: poison += tile<6>(d + q, width, active, f, sv, b, out); break;
            case 5: poison += tile<5>(d + q, width, active, f, sv, b, out); break;
            case 4: poison += tile<4>(d + q, width, active, f, sv, b, out); break;
            case 3: poison += tile<3>(d + q, width, active, f, sv, b, out); break;
            case 2: poison += tile<2>(d + q, width, active, f, sv, b, out); break;
            case 1: poison += tile<1>(d + q, width, active, f, sv, b, out); break;
            default: break;
        }
    }
    bool finite = all_zero4(poison);
    if (width % 4)
        for (std::size_t f = 0; f < frames; ++f) {
            const std::size_t last = width - 2;
            double x = 0.0, y = 0.0;
            for (std::size_t k = active.start[f]; k < active.start[f + 1]; ++k) {
                const double* r = d + active.index[k] * width + last;
                x += active.weight[k] * r[0], y += active.weight[k] * r[1];
            }
            finite = finite && std::isfinite(x) && std::isfinite(y);
            const double bx = base ? base[last] : 0.0, by = base ? base[last + 1] : 0.0;
            dP[f * out_stride + last] = bx + x * scale.x;
            dP[f * out_stride + last + 1] = by + y * scale.y;
        }
    return finite;
}

// all_finite in the x86-64-v3 clone (an integer test per double, four at a time there).
LIANPU_HOT bool finite_run(const double* v, std::size_t n) { return all_finite(v, n); }

// The first non-finite value of D, if any, as an InputError naming its action.
void check_finite_displacements(const double* d, std::size_t aus, std::size_t width) {
    if (finite_run(d, aus * width)) return;
    for (std::size_t q = 0; q < aus * width; ++q)
        if (!std::isfinite(d[q]))
            fail("D", "expected finite relative displacements, got a non-finite value in "
                      "action " +
                          std::to_string(q / width));
}

void check_finite_intensities(const double* alpha, std::size_t n) {
    if (finite_run(alpha, n)) return;
    for (std::size_t q = 0; q < n; ++q)
        if (!std::isfinite(alpha[q]))
            fail("alpha", "expected finite intensities, got " + repr(alpha[q]) + " at flat index " +
                              std::to_string(q));
}

}  // namespace

void accumulate(const Vec2* D, std::size_t aus, std::size_t count, const double* alpha,
                std::size_t frames, Vec2 box_size, double gain, Vec2* dP) {
    const auto* d = reinterpret_cast<const double*>(D);
    const std::size_t width = 2 * count;  // plain doubles: x, y, x, y, ...
    check_finite_intensities(alpha, frames * aus);
    const Active active(alpha, frames, aus);
    // Finiteness of D without a pass of its own over the rows that are read anyway: their
    // values reach the sums, which weighted_sum checks. Rows idle in every frame are
    // checked here.
    for (std::size_t a = 0; a < aus; ++a)
        if (!active.ever[a] && !finite_run(d + a * width, width))
            check_finite_displacements(d, aus, width);
    if (!weighted_sum(d, aus, width, active, frames, gain * box_size, nullptr,
                      reinterpret_cast<double*>(dP), width)) {
        check_finite_displacements(d, aus, width);
        // Finite input, and yet a sum is not: it overflowed. Refused, as Rig::evaluate
        // refuses the displacements it would apply.
        fail("D", "expected displacements whose weighted sum (times gain and box size) is "
                  "finite, got one that overflows");
    }
}

std::size_t Rig::add(BoundPoints bound, std::vector<Vec2> D) {
    if (frozen_)
        throw InputError("Rig.add: this Rig is frozen (it has been evaluated): a Rig takes "
                         "every class before its first evaluate; build a new one");
    const Lattice& lat = bound.lattice();
    const std::size_t count = lat.count(), n = bound.size();
    if (D.size() != aus_ * count)
        fail("D", "expected " + std::to_string(aus_) + " x " + std::to_string(count) +
                      " displacements, got " + std::to_string(D.size()));
    check_finite_displacements(reinterpret_cast<const double*>(D.data()), aus_, 2 * count);
    Part part{bound.points(), {}, {}, size_};
    // The control displacements of each action that moves the class, at intensity 1.
    const Vec2 box_size(lat.box().width(), lat.box().height());
    std::vector<Vec2> dP;
    for (std::size_t a = 0; a < aus_; ++a) {
        const Vec2* row = D.data() + a * count;
        if (std::all_of(row, row + count, [](Vec2 v) { return v.x == 0.0 && v.y == 0.0; }))
            continue;
        part.acting.push_back(a);
        for (std::size_t q = 0; q < count; ++q) dP.push_back(row[q] * box_size);
    }
    // A point's displacement is a convex combination of its control points' (the basis is
    // non-negative and sums to 1, and the weights are positive), so finite dP give finite
    // u; were one to round past the largest double, evaluate() would refuse its sums.
    if (!all_finite(reinterpret_cast<const double*>(dP.data()), 2 * dP.size()))
        fail("D", "expected displacements whose product with the box size is finite, got one "
                  "that overflows");
    part.u.resize(part.acting.size() * n);
    if (!part.acting.empty()) bound.displacements(dP.data(), part.acting.size(), part.u.data());
    size_ += n;
    parts_.push_back(std::move(part));
    return size_ - n;
}

void Rig::evaluate(const double* alpha, std::size_t frames, double gain, Vec2* out) const {
    check_finite_intensities(alpha, frames * aus_);
    Active active;  // a part's actions (its acting ones) with a nonzero intensity
    for (const Part& part : parts_) {
        const std::size_t n = part.points.size(), k = part.acting.size();
        const auto* points = reinterpret_cast<const double*>(part.points.data());
        auto* first = reinterpret_cast<double*>(out + part.offset);
        active.fill(alpha, frames, aus_, part.acting.data(), k);
        if (!weighted_sum(reinterpret_cast<const double*>(part.u.data()), k, 2 * n, active, frames,
                          Vec2(gain), points, first, 2 * size_))
            fail("alpha", "expected intensities that move the points by finite amounts, got "
                          "a weighted sum (times gain) that overflows");
    }
}

}  // namespace lianpu
