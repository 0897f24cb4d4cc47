// lianpu::rasterize on a drawing in a file, for callgrind (see callgrind_raster.py).
//
//   raster_driver FILE [REPEAT]
//
// FILE, little-endian: six int64 (points, rings, fills, layers, width, height), the scale
// (float64), then the points (float64 x, y), the ring, fill and layer offsets (int64, each
// count + 1), the fill rules (one byte each: 0 nonzero, 1 evenodd) and the layers' straight
// RGBA colours (float64, 4 each). Prints a hash of the image (to tell that two builds give
// the same bytes) and the best time per call of REPEAT calls (default 1), which callgrind
// makes meaningless but a plain run does not.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "lianpu/rasterize.hpp"

namespace {

template <class T>
bool read(std::FILE* file, T* out, std::size_t count) {
    return std::fread(out, sizeof(T), count, file) == count;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE [REPEAT]\n", argv[0]);
        return 2;
    }
    std::FILE* file = std::fopen(argv[1], "rb");
    if (!file) {
        std::perror(argv[1]);
        return 1;
    }
    std::int64_t head[6];
    double scale = 0;
    bool ok = read(file, head, 6) && read(file, &scale, 1);
    const auto count = [&](int k) { return static_cast<std::size_t>(ok ? head[k] : 0); };
    std::vector<lianpu::Vec2> points(count(0));
    std::vector<std::int64_t> rings(count(1) + 1), fills(count(2) + 1), layers(count(3) + 1);
    std::vector<lianpu::FillRule> rules(count(2));
    std::vector<double> colours(4 * count(3));
    ok = ok && read(file, points.data(), points.size()) && read(file, rings.data(), rings.size()) &&
         read(file, fills.data(), fills.size()) && read(file, rules.data(), rules.size()) &&
         read(file, layers.data(), layers.size()) && read(file, colours.data(), colours.size());
    std::fclose(file);
    if (!ok) {
        std::fprintf(stderr, "%s: expected the layout of callgrind_raster.py\n", argv[1]);
        return 1;
    }
    const lianpu::RasterDrawing drawing{points.data(),  points.size(), rings.data(), count(1),
                                        fills.data(),   rules.data(),  count(2),     layers.data(),
                                        colours.data(), count(3)};
    std::vector<std::uint8_t> image(4 * count(4) * count(5));
    lianpu::RasterTarget target;
    target.scale = scale;
    target.width = static_cast<int>(head[4]);
    target.height = static_cast<int>(head[5]);
    target.image = image.data();
    const int repeat = argc > 2 ? std::atoi(argv[2]) : 1;
    double best = 1e300;
    for (int r = 0; r < repeat; ++r) {
        const auto start = std::chrono::steady_clock::now();
        lianpu::rasterize(drawing, target);
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
        best = std::min(best, took.count());
    }
    std::uint64_t hash = 1469598103934665603ULL;  // FNV-1a
    for (std::uint8_t b : image) hash = (hash ^ b) * 1099511628211ULL;
    std::printf("%016llx %.3f ms\n", static_cast<unsigned long long>(hash), best * 1e3);
}
