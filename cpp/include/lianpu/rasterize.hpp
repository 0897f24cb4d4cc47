// Analytic-area rasterisation of filled polylines, composited layer by layer into RGBA.
//
// A drawing is a three-level grouping of one point array: points -> rings (closed
// polylines, the closing edge implicit) -> fills (rings under one fill rule, as an SVG
// <path>) -> layers (fills painted in one colour; a layer covers the union of its fills,
// as lianpu.raster.shape_coverage does). Layers are composited in order with "over".
//
// Coverage is the exact area of each pixel that is inside (float64 geometry, float32
// local coordinates): every edge is cut into pieces, one per pixel cell it crosses, and
// each row is swept once over its sorted pieces accumulating signed area (the cell method
// of font rasterisers). Signed area equals the covered area only where the winding number
// takes at most two adjacent values inside the pixel; the pixels where it may take more
// (pieces of two fills, two passes of the boundary, or a boundary turning in y over more
// than two pieces) are computed exactly from their pieces, slab by slab between the
// pieces' end and crossing heights. Work is proportional to the pieces (edge length in
// pixels) plus one store per pixel of the image, never to the image per layer.
#pragma once

#include <cstddef>
#include <cstdint>

#include "vec2.hpp"

namespace lianpu {

enum class FillRule : std::uint8_t { nonzero = 0, evenodd = 1 };

// The geometry and colours, in canvas units. Offsets are CSR-style: ring r holds points
// [ring_offsets[r], ring_offsets[r + 1]), fill f rings [fill_offsets[f], ...), layer l
// fills [layer_offsets[l], ...); each offsets array has count + 1 entries, starts at 0 and
// ends at the count of the level below.
struct RasterDrawing {
    const Vec2* points = nullptr;
    std::size_t point_count = 0;
    const std::int64_t* ring_offsets = nullptr;
    std::size_t ring_count = 0;
    const std::int64_t* fill_offsets = nullptr;
    const FillRule* fill_rules = nullptr;  // one per fill
    std::size_t fill_count = 0;
    const std::int64_t* layer_offsets = nullptr;
    const double* colours = nullptr;  // layer_count x 4: straight RGBA, 0..1, opacity folded in
    std::size_t layer_count = 0;
};

// Where and how to paint. Pixel (row r, column c) is the square [c, c+1) x [r, r+1) of
// pixel space, where a canvas point p maps to scale * p + offset.
struct RasterTarget {
    double scale = 1.0;                  // pixels per canvas unit, > 0
    Vec2 offset{0.0, 0.0};               // pixels
    int width = 0;                       // columns, 1..kMaxRasterSide
    int height = 0;                      // rows, 1..kMaxRasterSide
    const double* background = nullptr;  // straight RGBA 0..1 under everything, or null
    bool premultiplied = false;          // image holds premultiplied RGBA rather than straight
    std::uint8_t* image = nullptr;       // height x width x 4, written entirely
    float* coverage = nullptr;           // layer_count x height x width, or null; must be
                                         // zero on entry (only covered pixels are written)
};

// Largest width or height accepted, px.
constexpr int kMaxRasterSide = 1 << 16;
// Farthest a point may map from the origin of pixel space, px: beyond, the pieces' float64
// arithmetic would lose whole pixels.
constexpr double kMaxPixelOffset = 1e15;
// Most pixel cells one layer's edges may cross (32 bytes each): a budget against drawings
// whose edges sweep the image millions of times.
constexpr std::size_t kMaxLayerPieces = std::size_t{1} << 25;

// Checks every input (throws InputError naming the argument), then rasterises. Single
// threaded; writes nothing but the target's buffers. Its working buffers are kept per
// thread for the next call (up to 16 MB, about four times a makeup's at 2048 px).
void rasterize(const RasterDrawing& drawing, const RasterTarget& target);

// The coverage of a pixel from the signed area A of the winding number over it, exact when
// the winding takes at most two adjacent values there: min(1, |A|) under nonzero, the
// distance of |A| to the nearest even number under evenodd.
double coverage_from_area(double area, FillRule rule);

}  // namespace lianpu
