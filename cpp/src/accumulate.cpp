#include "lianpu/accumulate.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"
#include "lianpu/simd.hpp"

namespace lianpu {

LIANPU_HOT void accumulate(const Vec2* D, std::size_t aus, std::size_t count,
                           const double* alpha, std::size_t frames, Vec2 box_size,
                           double gain, Vec2* dP) {
    const double* d = &D[0].x;
    const std::size_t width = 2 * count;  // plain doubles, so the loops vectorise
    if (!all_finite(d, aus * width))
        for (std::size_t q = 0; q < aus * width; ++q)
            if (!std::isfinite(d[q]))
                fail("D", "expected finite relative displacements, got a non-finite value in "
                          "action " + std::to_string(q / width));
    if (!all_finite(alpha, frames * aus))
        for (std::size_t q = 0; q < frames * aus; ++q)
            if (!std::isfinite(alpha[q]))
                fail("alpha", "expected finite intensities, got " + std::to_string(alpha[q]) +
                                  " at flat index " + std::to_string(q));
    // Four actions per pass over the sum: each action streams through memory once, and the
    // sum (small, in cache) is read and written a quarter as often. Idle actions (most, in
    // most frames) are skipped.
    const double sx = gain * box_size.x, sy = gain * box_size.y;
    std::vector<std::size_t> active;
    for (std::size_t f = 0; f < frames; ++f) {
        const double* w = alpha + f * aus;
        double* out = &dP[f * count].x;
        active.clear();
        for (std::size_t a = 0; a < aus; ++a)
            if (w[a] != 0.0) active.push_back(a);
        for (std::size_t q = 0; q < width; ++q) out[q] = 0.0;
        std::size_t k = 0;
        for (; k + 4 <= active.size(); k += 4) {
            const double* d0 = d + active[k] * width;
            const double* d1 = d + active[k + 1] * width;
            const double* d2 = d + active[k + 2] * width;
            const double* d3 = d + active[k + 3] * width;
            const double w0 = w[active[k]], w1 = w[active[k + 1]];
            const double w2 = w[active[k + 2]], w3 = w[active[k + 3]];
            for (std::size_t q = 0; q < width; ++q)
                out[q] += (w0 * d0[q] + w1 * d1[q]) + (w2 * d2[q] + w3 * d3[q]);
        }
        for (; k < active.size(); ++k) {
            const double* da = d + active[k] * width;
            const double wa = w[active[k]];
            for (std::size_t q = 0; q < width; ++q) out[q] += wa * da[q];
        }
        for (std::size_t q = 0; q < width; q += 2) {
            out[q] *= sx;
            out[q + 1] *= sy;
        }
    }
}

std::size_t Rig::add(BoundPoints bound, std::vector<Vec2> D) {
    const std::size_t expected = aus_ * bound.lattice().count();
    if (D.size() != expected)
        fail("D", "expected " + std::to_string(aus_) + " x " +
                      std::to_string(bound.lattice().count()) + " displacements, got " +
                      std::to_string(D.size()));
    const std::size_t offset = size_;
    size_ += bound.size();
    parts_.push_back(Part{std::move(bound), std::move(D), offset});
    return offset;
}

void Rig::evaluate(const double* alpha, std::size_t frames, double gain, Vec2* out) const {
    std::vector<Vec2> dP;
    for (const Part& part : parts_) {
        const Lattice& lat = part.bound.lattice();
        dP.resize(frames * lat.count());
        accumulate(part.D.data(), aus_, lat.count(), alpha, frames,
                   Vec2(lat.box().width(), lat.box().height()), gain, dP.data());
        part.bound.apply(dP.data(), frames, out + part.offset, size_);
    }
}

}  // namespace lianpu
