// flatten_cubics on the cubics in a file, for callgrind (see callgrind_flatten.py).
//
//   flatten_driver FILE TOL [REPEAT]
//
// FILE holds S x 4 x 2 little-endian float64 control points. Prints the output's point count
// and the best time per call of REPEAT calls (default 1), which callgrind makes meaningless
// but a plain run does not.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "lianpu/flatten.hpp"

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s FILE TOL [REPEAT]\n", argv[0]);
        return 2;
    }
    std::FILE* file = std::fopen(argv[1], "rb");
    if (!file) {
        std::perror(argv[1]);
        return 1;
    }
    std::vector<lianpu::Vec2> ctrl;
    lianpu::Vec2 v;
    while (std::fread(&v, sizeof v, 1, file) == 1) ctrl.push_back(v);
    std::fclose(file);
    const double tol = std::atof(argv[2]);
    const int repeat = argc > 3 ? std::atoi(argv[3]) : 1;
    std::size_t points = 0;
    double best = 1e300;
    for (int r = 0; r < repeat; ++r) {
        const auto start = std::chrono::steady_clock::now();
        points = lianpu::flatten_cubics(ctrl.data(), ctrl.size() / 4, tol).points.size();
        const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
        best = std::min(best, took.count());
    }
    std::printf("%zu points %.1f us\n", points, best * 1e6);
}
