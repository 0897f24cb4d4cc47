// A fast test that a run of doubles is finite.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace lianpu {

// True when no value is NaN or infinite: those are exactly the doubles whose exponent bits
// are all ones. An OR over integer tests vectorises (a floating-point sum would not, since
// it may not be reordered).
inline bool all_finite(const double* v, std::size_t n) {
    constexpr std::uint64_t kExponent = 0x7ff0000000000000ull;
    std::uint64_t bad = 0;
    for (std::size_t q = 0; q < n; ++q) {
        std::uint64_t bits;
        std::memcpy(&bits, v + q, sizeof bits);
        bad |= static_cast<std::uint64_t>((bits & kExponent) == kExponent);
    }
    return bad == 0;
}

}  // namespace lianpu
