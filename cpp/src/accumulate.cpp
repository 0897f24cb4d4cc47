#include "lianpu/accumulate.hpp"

#include <cmath>
#include <string>

#include "lianpu/errors.hpp"
#include "lianpu/simd.hpp"

namespace lianpu {

LIANPU_HOT void accumulate(const Vec2* D, std::size_t aus, std::size_t count,
                           const double* alpha, std::size_t frames, Vec2 box_size,
                           double gain, Vec2* dP) {
    for (std::size_t q = 0; q < aus * count; ++q)
        if (!std::isfinite(D[q].x) || !std::isfinite(D[q].y))
            fail("D", "expected finite relative displacements, got a non-finite value in "
                      "action " + std::to_string(q / count));
    for (std::size_t q = 0; q < frames * aus; ++q)
        if (!std::isfinite(alpha[q]))
            fail("alpha", "expected finite intensities, got " + std::to_string(alpha[q]) +
                              " at flat index " + std::to_string(q));
    // Plain doubles so that the loop over control points vectorises.
    const double* d = &D[0].x;
    const std::size_t width = 2 * count;
    for (std::size_t f = 0; f < frames; ++f) {
        double* out = &dP[f * count].x;
        for (std::size_t q = 0; q < width; ++q) out[q] = 0.0;
        for (std::size_t a = 0; a < aus; ++a) {
            const double w = alpha[f * aus + a];
            if (w == 0.0) continue;  // most AUs are idle in most frames
            const double* da = d + a * width;
            for (std::size_t q = 0; q < width; ++q) out[q] += w * da[q];
        }
        const double sx = gain * box_size.x, sy = gain * box_size.y;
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
