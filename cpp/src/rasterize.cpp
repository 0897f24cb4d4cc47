#include "lianpu/rasterize.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lianpu/errors.hpp"
#include "lianpu/finite.hpp"
#include "lianpu/simd.hpp"
#include "vec4.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace lianpu {

namespace {

// One edge's part inside one pixel cell, in the cell's own coordinates ([0, 1]^2, y down).
// Float32 is enough there (a coverage error of about 1e-7) and halves the memory of the
// largest drawings.
struct Piece {
    std::int32_t column;
    std::int32_t row;
    std::int32_t fill;  // index of the fill within its layer
    std::int32_t run;   // consecutive pieces of one ring in one cell share a run
    float x0, y0, x1, y1;
};

// Cuts a layer's edges into pieces, clipped to the image: parts above or below it are
// dropped (they change no pixel's winding), parts right of it too, and parts left of it
// become vertical pieces on its left border (x = 0), which change the winding of the
// pixels to their right exactly as the original edge did.
class PieceCutter {
  public:
    PieceCutter(int width, int height, std::vector<Piece>& out)
        : width_(width), height_(height), out_(out) {}

    void begin_ring(int fill) {
        fill_ = fill;
        ring_first_ = out_.size();
        last_column_ = -1;
        last_row_ = -1;
        run_start_ = out_.size();
    }

    // Edge from a to b, pixel space.
    void edge(Vec2 a, Vec2 b) {
        const double H = height_;
        if (a.y == b.y) {
            // Horizontal: it changes no pixel's signed area, but the winding differs above
            // and below it, so the pixels it crosses are cells, not runs of one winding.
            // On a row border or outside the image it is inside no pixel.
            if (!(a.y > 0 && a.y < H) || a.y == std::floor(a.y)) return;
            const double x0 = std::clamp(a.x, 0.0, double(width_));
            const double x1 = std::clamp(b.x, 0.0, double(width_));
            if (x0 != x1) row_segment(int(std::floor(a.y)), x0, a.y, x1, b.y);
            return;
        }
        if ((a.y <= 0 && b.y <= 0) || (a.y >= H && b.y >= H)) return;
        // x as a function of y along the edge, one formula for every cut, so that the end
        // of one piece is bit for bit the start of the next; through the fraction of the
        // way, which stays in [0, 1] however steep or long the edge.
        // At the edge's own ends the fraction is exactly 0 or 1, so the division (the
        // cutter's dearest operation) is skipped there without changing a bit.
        const auto x_at = [&](double y) {
            const double t = y == a.y ? 0.0 : y == b.y ? 1.0 : (y - a.y) / (b.y - a.y);
            return a.x + (b.x - a.x) * t;
        };
        const double ya = std::clamp(a.y, 0.0, H);
        const double yb = std::clamp(b.y, 0.0, H);
        // The heights where the edge crosses x = 0 and x = width, in travel order.
        double cuts[4];
        int n = 0;
        cuts[n++] = ya;
        const double lo = std::min(ya, yb), hi = std::max(ya, yb);
        for (double X : {0.0, double(width_)}) {
            if ((a.x < X) == (b.x < X)) continue;
            const double y = a.y + (b.y - a.y) * ((X - a.x) / (b.x - a.x));
            if (y > lo && y < hi) cuts[n++] = y;
        }
        if (n == 3 && (cuts[2] - cuts[1]) * (yb - ya) < 0) std::swap(cuts[1], cuts[2]);
        cuts[n++] = yb;
        const double W = width_;
        // An edge whose ends are both well inside the image's columns is inside them all
        // along: its mid-point need not be computed to place it. The margin (a billionth of
        // the width) dwarfs the rounding of that mid-point (a few ulps of the width), so
        // the shortcut decides as the mid-point would.
        const double margin = 1e-9 * W;
        const bool within = std::min(a.x, b.x) > margin && std::max(a.x, b.x) < W - margin;
        for (int k = 0; k + 1 < n; ++k) {
            const double y0 = cuts[k], y1 = cuts[k + 1];
            if (y0 == y1) continue;
            const double xm = within ? 0.5 * W : x_at(0.5 * (y0 + y1));
            if (xm >= W) continue;  // right of the image
            if (xm <= 0) {
                walk(0.0, y0, 0.0, y1);  // left of it: onto the left border
            } else {
                walk(std::clamp(x_at(y0), 0.0, W), y0, std::clamp(x_at(y1), 0.0, W), y1);
            }
        }
    }

    void end_ring() {
        // The ring is closed: when its last run ends in the cell where its first began,
        // the two are one pass of the boundary through that cell.
        if (run_start_ > ring_first_ && run_start_ < out_.size()) {
            const Piece& first = out_[ring_first_];
            const Piece& last = out_.back();
            if (first.column == last.column && first.row == last.row)
                for (std::size_t k = run_start_; k < out_.size(); ++k) out_[k].run = first.run;
        }
    }

  private:
    // Floor and ceiling of a coordinate inside the image (0 <= v <= 2^16, give or take
    // an ulp above): by truncation, the floor of any v >= 0 below 2^31, where std::floor
    // and std::ceil were a dozen instructions each outside the SSE4.1 clone (row_segment
    // is not inlined into it).
    static int floor_of(double v) { return int(v); }
    static int ceil_of(double v) {
        const int i = int(v);
        return i + (double(i) < v);
    }

    // A segment inside the image, [0, width] x [0, height], cut at every row it crosses.
    void walk(double x0, double y0, double x1, double y1) {
        const bool down = y1 > y0;
        const int first = down ? floor_of(y0) : ceil_of(y0) - 1;
        const int last = down ? ceil_of(y1) - 1 : floor_of(y1);
        const int step = down ? 1 : -1;
        const int rows = std::max(0, (last - first) * step) + 1;
        double ys = y0, xs = x0;
        for (int k = 0, r = first; k < rows; ++k, r += step) {
            const bool end = k + 1 == rows;
            const double ye = end ? y1 : (down ? r + 1.0 : double(r));
            const double xe = end ? x1 : x0 + (x1 - x0) * ((ye - y0) / (y1 - y0));
            row_segment(std::clamp(r, 0, height_ - 1), xs, ys, xe, ye);
            xs = xe;
            ys = ye;
        }
    }

    // A segment within one row, cut at every column it crosses.
    void row_segment(int row, double x0, double y0, double x1, double y1) {
        if (x0 == x1) {
            emit(std::clamp(floor_of(x0), 0, width_ - 1), row, x0, y0, x1, y1);
            return;
        }
        const bool right = x1 > x0;
        const int first = right ? floor_of(x0) : ceil_of(x0) - 1;
        const int last = right ? ceil_of(x1) - 1 : floor_of(x1);
        const int step = right ? 1 : -1;
        const int columns = std::max(0, (last - first) * step) + 1;
        double xs = x0, ys = y0;
        for (int k = 0, c = first; k < columns; ++k, c += step) {
            const bool end = k + 1 == columns;
            const double xe = end ? x1 : (right ? c + 1.0 : double(c));
            const double ye = end ? y1 : y0 + (y1 - y0) * ((xe - x0) / (x1 - x0));
            emit(std::clamp(c, 0, width_ - 1), row, xs, ys, xe, ye);
            xs = xe;
            ys = ye;
        }
    }

    // Inlined: see rasterize_checked.
    LIANPU_INLINE void emit(int column, int row, double x0, double y0, double x1, double y1) {
        const auto local = [](double v, int base) {
            return static_cast<float>(std::clamp(v - base, 0.0, 1.0));
        };
        const float lx0 = local(x0, column), ly0 = local(y0, row);
        const float lx1 = local(x1, column), ly1 = local(y1, row);
        if (ly0 == ly1 && lx0 == lx1) return;  // a point: nothing
        if (column != last_column_ || row != last_row_) {
            ++runs_;
            run_start_ = out_.size();
            last_column_ = column;
            last_row_ = row;
        }
        if (out_.size() >= kMaxLayerPieces)
            fail("points", "one layer's edges cross more than " + std::to_string(kMaxLayerPieces) +
                               " pixel cells; expected a drawing of at most that many");
        // Written field by field into the vector, not built aside and copied: the copy's wide
        // loads of the narrow stores just made would stall on store forwarding.
        Piece& p = out_.emplace_back();
        p.column = column;
        p.row = row;
        p.fill = fill_;
        p.run = runs_;
        p.x0 = lx0;
        p.y0 = ly0;
        p.x1 = lx1;
        p.y1 = ly1;
    }

    int width_, height_;
    std::vector<Piece>& out_;
    int fill_ = 0;
    std::int32_t runs_ = 0;
    std::size_t ring_first_ = 0, run_start_ = 0;
    int last_column_ = -1, last_row_ = -1;
};

// The nearest whole number to a sum of signed heights that should be one (a winding).
long long whole(double v) { return static_cast<long long>(v + (v >= 0 ? 0.5 : -0.5)); }

bool inside(long long winding, FillRule rule) {
    return rule == FillRule::nonzero ? winding != 0 : (winding & 1) != 0;
}

// A piece crossing a horizontal line, within one slab of a cell.
struct Crossing {
    double x;
    int slot;  // which of the cell's fills
    int direction;
};

// A piece of the cells left of the one computed, in the same run of adjacent cells: where
// it changes the winding along the cell's left border.
struct LeftSpan {
    int slot;
    int direction;
    double lo, hi;
};

// Pixels where the winding may take more than two values get the exact area inside: the
// pieces cut the cell into slabs between their end and crossing heights, within which
// they are disjoint straight lines, ordered left to right; between two neighbours the
// winding is constant and the region a trapezoid, of area height x width at mid-height.
class ExactCell {
  public:
    // `others_inside`: whether a fill without pieces in the cell covers it whole.
    // `base[slot]`: each of the cell's fills' winding left of the cell where no piece of
    // `left` spans the height. Returns the area inside, 0..1.
    double area(const Piece* pieces, std::size_t count, const std::vector<int>& slot_of,
                const std::vector<FillRule>& rules, const std::vector<long long>& base,
                const std::vector<LeftSpan>& left, bool others_inside) {
        // A boundary this dense in one pixel (more pieces than a pixel's worth of detail)
        // would make the pairwise crossings quadratic: uniform slabs, 256 to the pixel,
        // then bound the error by the few crossings inside each.
        constexpr std::size_t kExactPieces = 64;
        heights_.assign({0.0, 1.0});
        if (count <= kExactPieces) {
            for (std::size_t k = 0; k < count; ++k) {
                heights_.push_back(pieces[k].y0);
                heights_.push_back(pieces[k].y1);
                for (std::size_t q = k + 1; q < count; ++q) add_crossing(pieces[k], pieces[q]);
            }
        } else {
            for (int k = 1; k < 256; ++k) heights_.push_back(k / 256.0);
        }
        // The left spans' ends too: a slab's mid-height must never be a span's end (a
        // boundary's vertex in a cell to the left), or the strict tests below would count
        // neither of the two spans meeting there.
        for (const LeftSpan& s : left) {
            heights_.push_back(s.lo);
            heights_.push_back(s.hi);
        }
        std::sort(heights_.begin(), heights_.end());
        heights_.erase(std::unique(heights_.begin(), heights_.end()), heights_.end());

        double total = 0.0;
        const std::size_t slots = base.size();
        for (std::size_t h = 0; h + 1 < heights_.size(); ++h) {
            const double ya = heights_[h], yb = heights_[h + 1];
            if (!(yb > ya)) continue;
            const double ym = 0.5 * (ya + yb);
            winding_.assign(base.begin(), base.end());
            for (const LeftSpan& s : left)
                if (s.lo < ym && ym < s.hi) winding_[s.slot] += s.direction;
            crossings_.clear();
            for (std::size_t k = 0; k < count; ++k) {
                const Piece& p = pieces[k];
                const double lo = std::min(p.y0, p.y1), hi = std::max(p.y0, p.y1);
                if (!(lo < ym && ym < hi)) continue;
                const double x = p.x0 + (ym - p.y0) * (double(p.x1) - p.x0) / (double(p.y1) - p.y0);
                crossings_.push_back({x, slot_of[k], p.y1 > p.y0 ? 1 : -1});
            }
            std::sort(crossings_.begin(), crossings_.end(),
                      [](const Crossing& u, const Crossing& v) { return u.x < v.x; });
            int covering = others_inside ? 1 : 0;
            for (std::size_t s = 0; s < slots; ++s) covering += inside(winding_[s], rules[s]);
            double covered = 0.0, from = 0.0;
            for (const Crossing& c : crossings_) {
                const double x = std::clamp(c.x, 0.0, 1.0);
                if (covering > 0) covered += x - from;
                from = x;
                const bool was = inside(winding_[c.slot], rules[c.slot]);
                winding_[c.slot] += c.direction;
                covering += int(inside(winding_[c.slot], rules[c.slot])) - int(was);
            }
            if (covering > 0) covered += 1.0 - from;
            total += covered * (yb - ya);
        }
        return std::clamp(total, 0.0, 1.0);
    }

  private:
    void add_crossing(const Piece& p, const Piece& q) {
        // Segments p0 + t (p1 - p0) and q0 + u (q1 - q0) meet strictly inside both.
        const double px = p.x1 - p.x0, py = p.y1 - p.y0, qx = q.x1 - q.x0, qy = q.y1 - q.y0;
        const double denom = px * qy - py * qx;
        if (denom == 0) return;  // parallel or collinear: they never swap order
        const double rx = double(q.x0) - p.x0, ry = double(q.y0) - p.y0;
        const double t = (rx * qy - ry * qx) / denom;
        const double u = (rx * py - ry * px) / denom;
        if (t > 0 && t < 1 && u > 0 && u < 1) heights_.push_back(p.y0 + t * py);
    }

    std::vector<double> heights_;
    std::vector<long long> winding_;
    std::vector<Crossing> crossings_;
};

// A run of pixels of one row with one coverage: what a layer's sweep produces. A layer's
// spans come in row order and, within a row, left to right and without gaps (a gap is a
// span of coverage 0), so that the compositing merges them with the runs beneath without
// a branch on whether a span is there.
struct Span {
    std::int32_t row, x0, x1;
    float coverage;
};

// A growable array of plain records, its storage left uninitialised, appended to inline:
// std::vector::emplace_back was a call where the compiler did not inline it, 3 % of the
// instructions at 1024 px for the spans. The compositing writes its runs through data()
// into room it reserved.
template <class T>
class Records {
  public:
    std::size_t size() const { return size_; }
    std::size_t capacity() const { return capacity_; }
    bool empty() const { return size_ == 0; }
    const T* data() const { return data_.get(); }
    T* data() { return data_.get(); }
    T& back() { return data_[size_ - 1]; }
    void clear() { size_ = 0; }
    // Room for n more without growing.
    void reserve_more(std::size_t n) {
        if (size_ + n > capacity_) grow(size_ + n);
    }
    LIANPU_INLINE T& append() {
        if (size_ == capacity_) grow(2 * capacity_ + 16);
        return data_[size_++];
    }
    // After writing through data() into room made by reserve_more.
    void set_size(std::size_t size) {
        assert(size <= capacity_);
        size_ = size;
    }

  private:
    void grow(std::size_t capacity) {
        std::unique_ptr<T[]> data(new T[capacity]);
        std::copy(data_.get(), data_.get() + size_, data.get());
        data_ = std::move(data);
        capacity_ = capacity;
    }
    std::unique_ptr<T[]> data_;
    std::size_t size_ = 0, capacity_ = 0;
};

class SpanWriter {
  public:
    explicit SpanWriter(Records<Span>& out) : out_(out) {}
    void paint(int row, int x0, int x1, double cov) {
        if (!(cov > 0)) return;
        const float c = static_cast<float>(cov);
        // Neighbouring cells of one coverage (most often 1) make one span.
        if (!out_.empty()) {
            Span& last = out_.back();
            if (last.row == row) {
                if (last.x1 == x0 && last.coverage == c) {
                    last.x1 = x1;
                    return;
                }
                if (last.x1 < x0) append(row, last.x1, x0, 0.0f);
            }
        }
        append(row, x0, x1, c);
    }

  private:
    LIANPU_INLINE void append(int row, int x0, int x1, float c) {
        Span& span = out_.append();  // field by field, as PieceCutter::emit
        span.row = row;
        span.x0 = x0;
        span.x1 = x1;
        span.coverage = c;
    }

    Records<Span>& out_;
};

// Rasterises one layer: its fills' rings into pieces, pieces sorted by row and column,
// then one sweep per row.
class LayerRasterizer {
  public:
    // The image's size, before the first layer.
    void set_size(int width, int height) {
        width_ = width;
        height_ = height;
    }

    // Bytes held by the buffers, and their release (see Scratch).
    std::size_t held_bytes() const {
        return (pieces_.capacity() + sorted_.capacity()) * sizeof(Piece) +
               (row_starts_.capacity() + positions_.capacity()) * sizeof(std::size_t);
    }
    void release() { *this = LayerRasterizer(); }

    // Inlined: see rasterize_checked.
    LIANPU_INLINE void run(const RasterDrawing& d, const RasterTarget& t, std::size_t layer,
                           Records<Span>& spans) {
        SpanWriter painter(spans);
        const std::size_t f0 = d.layer_offsets[layer], f1 = d.layer_offsets[layer + 1];
        const std::size_t fills = f1 - f0;
        if (fills == 0) return;
        rules_.assign(d.fill_rules + f0, d.fill_rules + f1);
        pieces_.clear();
        // About one piece per pixel crossed, per edge: reserved once, not grown by doubling.
        double length = 0;
        const std::size_t p_first = d.ring_offsets[d.fill_offsets[f0]];
        const std::size_t p_last = d.ring_offsets[d.fill_offsets[f1]];
        for (std::size_t p = p_first + 1; p < p_last; ++p)
            length += std::abs(d.points[p].x - d.points[p - 1].x) +
                      std::abs(d.points[p].y - d.points[p - 1].y);
        const double estimate = 1.1 * t.scale * length + 2.0 * double(p_last - p_first);
        pieces_.reserve(std::size_t(std::min(estimate, double(kMaxLayerPieces))));
        PieceCutter cutter(width_, height_, pieces_);
        for (std::size_t f = f0; f < f1; ++f) {
            for (auto r = d.fill_offsets[f]; r < d.fill_offsets[f + 1]; ++r) {
                const std::size_t p0 = d.ring_offsets[r], p1 = d.ring_offsets[r + 1];
                if (p1 - p0 < 2) continue;  // a point: no area
                cutter.begin_ring(static_cast<int>(f - f0));
                Vec2 prev = t.scale * d.points[p1 - 1] + t.offset;
                for (std::size_t p = p0; p < p1; ++p) {
                    const Vec2 cur = t.scale * d.points[p] + t.offset;
                    cutter.edge(prev, cur);
                    prev = cur;
                }
                cutter.end_ring();
            }
        }
        if (pieces_.empty()) return;
        sort_pieces();
        // At most a span per cell, per gap between cells and per row's end.
        spans.reserve_more(2 * pieces_.size() + row_starts_.size());
        accumulated_.assign(fills, 0.0);
        inside_.assign(fills, 0);
        for (std::size_t k = 0; k + 1 < row_starts_.size(); ++k) {
            if (fills == 1)
                sweep_row<true>(row0_ + int(k), row_starts_[k], row_starts_[k + 1], painter);
            else
                sweep_row<false>(row0_ + int(k), row_starts_[k], row_starts_[k + 1], painter);
        }
    }

  private:
    void sort_pieces() {
        int lo = height_, hi = -1, left = width_, right = -1;
        for (const Piece& p : pieces_) {
            lo = std::min(lo, p.row);
            hi = std::max(hi, p.row);
            left = std::min(left, p.column);
            right = std::max(right, p.column);
        }
        row0_ = lo;
        // By row and, within a row, by column: a counting sort by column, then a stable one
        // by row (a radix sort of two digits), over the layer's columns and rows only. Both
        // passes are linear, and the pieces of one cell keep the order they were cut in.
        sorted_.resize(pieces_.size());
        counting_sort(
            pieces_.data(), sorted_.data(), pieces_.size(), std::size_t(right - left) + 1,
            [left](const Piece& p) { return std::size_t(p.column - left); }, nullptr);
        counting_sort(
            sorted_.data(), pieces_.data(), pieces_.size(), std::size_t(hi - lo) + 1,
            [lo](const Piece& p) { return std::size_t(p.row - lo); }, &row_starts_);
        std::swap(pieces_, sorted_);
    }

    // A stable counting sort of the n pieces at `in` into `out` by key(piece), in
    // [0, range); `starts`, if given, gets each key's first position and n last.
    //
    // A scatter is bound by latency, not bandwidth: consecutive pieces of one key (the
    // cells of a steep edge share a column) each wait for the count the one before stored.
    // So the input is cut in four, each quarter counted and scattered with positions of its
    // own, the four side by side: four independent chains. A key's pieces are placed
    // quarter after quarter, which keeps the sort stable.
    template <class Key>
    void counting_sort(const Piece* in, Piece* out, std::size_t n, std::size_t range, Key key,
                       std::vector<std::size_t>* starts) {
        constexpr std::size_t S = 4;
        const std::size_t q = n / S;  // quarters [s q, (s + 1) q), the last also [S q, n)
        positions_.assign(S * range, 0);
        std::size_t* const at = positions_.data();  // at[key * S + quarter]
        for (std::size_t k = 0; k < q; ++k)
            for (std::size_t s = 0; s < S; ++s) ++at[key(in[s * q + k]) * S + s];
        for (std::size_t k = S * q; k < n; ++k) ++at[key(in[k]) * S + S - 1];
        if (starts) starts->resize(range + 1);
        std::size_t sum = 0;
        for (std::size_t c = 0; c < range; ++c) {
            if (starts) (*starts)[c] = sum;
            for (std::size_t s = 0; s < S; ++s) sum += std::exchange(at[c * S + s], sum);
        }
        if (starts) (*starts)[range] = sum;
        for (std::size_t k = 0; k < q; ++k)
            for (std::size_t s = 0; s < S; ++s) {
                const Piece& p = in[s * q + k];
                out[at[key(p) * S + s]++] = p;
            }
        for (std::size_t k = S * q; k < n; ++k) out[at[key(in[k]) * S + S - 1]++] = in[k];
    }

    // A piece's signed area within its cell: the part of the cell right of it, times its
    // height's sign.
    static double cell_area(const Piece& p) {
        return (double(p.y1) - p.y0) * (1.0 - 0.5 * (double(p.x0) + p.x1));
    }

    void set_inside(int fill) {
        const bool now = inside(whole(accumulated_[fill]), rules_[fill]);
        inside_count_ += int(now) - int(inside_[fill]);
        inside_[fill] = now;
    }

    // One row's pieces [begin, end) into spans. A layer of one fill (most are) keeps its
    // sum and whether it is inside in registers, with its rule known: the same numbers, in
    // the same order, as the general case's per-fill sums and count of fills inside.
    template <bool OneFill>
    void sweep_row(int row, std::size_t begin, std::size_t end, SpanWriter& painter) {
        const FillRule rule = rules_[0];  // OneFill's
        double sum = 0.0;                 // OneFill's signed area so far along the row
        bool in = false;                  // and whether it is inside
        inside_count_ = 0;
        const auto inside_any = [&] { return OneFill ? in : inside_count_ > 0; };
        int next_column = 0;            // the first column not yet painted
        std::size_t run_begin = begin;  // first piece of the current run of adjacent cells
        std::size_t k = begin;
        while (k < end) {
            const int column = sorted_[k].column;
            std::size_t j = k + 1;
            while (j < end && sorted_[j].column == column) ++j;
            if (column > next_column) {
                // A gap: no edge inside, so one winding number over it.
                if (inside_any()) painter.paint(row, next_column, column, 1.0);
                run_begin = k;
            }
            if constexpr (OneFill) {
                double coverage;
                if (j == k + 1) {
                    coverage = coverage_from_area(sum + cell_area(sorted_[k]), rule);
                } else {  // the general case's state, for its cells of several pieces
                    accumulated_[0] = sum;
                    inside_[0] = in;
                    inside_count_ = in;
                    coverage = cell_coverage(k, j, run_begin);
                }
                painter.paint(row, column, column + 1, coverage);
                for (std::size_t q = k; q < j; ++q) sum += double(sorted_[q].y1) - sorted_[q].y0;
                in = inside(whole(sum), rule);
            } else {
                painter.paint(row, column, column + 1, cell_coverage(k, j, run_begin));
                int last_fill = -1;
                for (std::size_t q = k; q < j; ++q) {
                    accumulated_[sorted_[q].fill] += double(sorted_[q].y1) - sorted_[q].y0;
                    if (sorted_[q].fill != last_fill && last_fill >= 0) set_inside(last_fill);
                    last_fill = sorted_[q].fill;
                }
                set_inside(last_fill);
            }
            next_column = column + 1;
            k = j;
        }
        if (inside_any() && next_column < width_) painter.paint(row, next_column, width_, 1.0);
        if constexpr (!OneFill) {
            // Closed rings leave every sum at 0 except for their parts right of the image:
            // the sums of the row's fills are cleared, or all of them where that is fewer
            // stores.
            if (accumulated_.size() <= end - begin) {
                std::fill(accumulated_.begin(), accumulated_.end(), 0.0);
                std::fill(inside_.begin(), inside_.end(), 0);
            } else {
                for (std::size_t q = begin; q < end; ++q) {
                    accumulated_[sorted_[q].fill] = 0.0;
                    inside_[sorted_[q].fill] = 0;
                }
            }
        }
    }

    double cell_coverage(std::size_t k, std::size_t j, std::size_t run_begin) {
        const Piece& first = sorted_[k];
        // Another fill covering the pixel whole: no need to know this one's area there.
        const bool covered = inside_count_ - inside_[first.fill] > 0;
        if (j == k + 1) {  // one piece, the most common cell: the case below, its loops unrolled
            if (covered) return 1.0;
            return coverage_from_area(accumulated_[first.fill] + cell_area(first),
                                      rules_[first.fill]);
        }
        bool simple = true, up = false, down = false;
        for (std::size_t q = k; q < j && simple; ++q) {
            const Piece& p = sorted_[q];
            simple = p.fill == first.fill && p.run == first.run;
            down |= p.y1 > p.y0;
            up |= p.y1 < p.y0;
        }
        // One pass of one fill's boundary, monotone in y or of two pieces (which meet only at
        // their shared vertex), cannot cross itself: it splits the pixel in two regions whose
        // windings differ by one, so the signed area decides.
        if (simple && (!(up && down) || j - k <= 2)) {
            if (covered) return 1.0;
            double area = accumulated_[first.fill];
            for (std::size_t q = k; q < j; ++q) area += cell_area(sorted_[q]);
            return coverage_from_area(area, rules_[first.fill]);
        }
        // The cell's fills, as slots 0..S-1.
        slot_fill_.clear();
        slot_of_.resize(j - k);
        for (std::size_t q = k; q < j; ++q) {
            const int f = sorted_[q].fill;
            auto it = std::find(slot_fill_.begin(), slot_fill_.end(), f);
            if (it == slot_fill_.end()) it = slot_fill_.insert(slot_fill_.end(), f);
            slot_of_[q - k] = int(it - slot_fill_.begin());
        }
        const std::size_t slots = slot_fill_.size();
        slot_rules_.resize(slots);
        base_.assign(slots, 0);
        int others = inside_count_;
        std::vector<double>& left_sum = left_sum_;  // a member: no allocation per cell
        left_sum.assign(slots, 0.0);
        left_.clear();
        for (std::size_t q = run_begin; q < k; ++q) {
            const Piece& p = sorted_[q];
            const auto it = std::find(slot_fill_.begin(), slot_fill_.end(), p.fill);
            if (it == slot_fill_.end()) continue;
            const int s = int(it - slot_fill_.begin());
            left_sum[s] += double(p.y1) - p.y0;
            left_.push_back({s, p.y1 > p.y0 ? 1 : -1, std::min<double>(p.y0, p.y1),
                             std::max<double>(p.y0, p.y1)});
        }
        for (std::size_t s = 0; s < slots; ++s) {
            const int f = slot_fill_[s];
            slot_rules_[s] = rules_[f];
            others -= inside_[f];
            // The winding over the gap before this run of cells, a whole number.
            base_[s] = whole(accumulated_[f] - left_sum[s]);
        }
        return exact_.area(&sorted_[k], j - k, slot_of_, slot_rules_, base_, left_, others > 0);
    }

    int width_ = 0, height_ = 0;
    std::vector<FillRule> rules_;
    std::vector<Piece> pieces_, sorted_;
    std::vector<std::size_t> row_starts_, positions_;
    int row0_ = 0;
    std::vector<double> accumulated_;  // per fill: signed area so far along the row
    std::vector<std::uint8_t> inside_;
    int inside_count_ = 0;
    std::vector<int> slot_fill_, slot_of_;
    std::vector<FillRule> slot_rules_;
    std::vector<long long> base_;
    std::vector<double> left_sum_;
    std::vector<LeftSpan> left_;
    ExactCell exact_;
};

void check_offsets(const std::int64_t* offsets, std::size_t count, std::size_t total,
                   const char* name, const char* what) {
    if (offsets[0] != 0)
        fail(name, std::string("expected 0 first, got ") + std::to_string(offsets[0]));
    for (std::size_t k = 0; k < count; ++k)
        if (offsets[k + 1] < offsets[k])
            fail(name, "expected non-decreasing offsets, got " + std::to_string(offsets[k + 1]) +
                           " after " + std::to_string(offsets[k]) + " at index " +
                           std::to_string(k + 1));
    if (offsets[count] != static_cast<std::int64_t>(total))
        fail(name, std::string("expected the last offset to be the number of ") + what + ", " +
                       std::to_string(total) + ", got " + std::to_string(offsets[count]));
}

void check_colour(const double* c, const std::string& name) {
    for (int k = 0; k < 4; ++k)
        if (!(c[k] >= 0.0 && c[k] <= 1.0))
            fail(name, "expected straight RGBA in 0..1, got component " + std::to_string(k) +
                           " = " + repr(c[k]));
}

void check(const RasterDrawing& d, const RasterTarget& t) {
    if (!(std::isfinite(t.scale) && t.scale > 0))
        fail("scale",
             "expected a positive finite number of pixels per canvas unit, got " + repr(t.scale));
    if (!(std::isfinite(t.offset.x) && std::isfinite(t.offset.y)))
        fail("offset", "expected finite (x, y) pixels, got (" + repr(t.offset.x) + ", " +
                           repr(t.offset.y) + ")");
    if (t.width < 1 || t.width > kMaxRasterSide)
        fail("width", "expected 1.." + std::to_string(kMaxRasterSide) + " px, got " +
                          std::to_string(t.width));
    if (t.height < 1 || t.height > kMaxRasterSide)
        fail("height", "expected 1.." + std::to_string(kMaxRasterSide) + " px, got " +
                           std::to_string(t.height));
    if (t.background) check_colour(t.background, "background");
    check_offsets(d.ring_offsets, d.ring_count, d.point_count, "ring_offsets", "points");
    check_offsets(d.fill_offsets, d.fill_count, d.ring_count, "fill_offsets", "rings");
    check_offsets(d.layer_offsets, d.layer_count, d.fill_count, "layer_offsets", "fills");
    for (std::size_t l = 0; l < d.layer_count; ++l)
        check_colour(d.colours + 4 * l, "colours[" + std::to_string(l) + "]");
    if (d.point_count && !all_finite(&d.points->x, 2 * d.point_count))
        for (std::size_t k = 0; k < d.point_count; ++k)
            if (!(std::isfinite(d.points[k].x) && std::isfinite(d.points[k].y)))
                fail("points", "point " + std::to_string(k) +
                                   ": expected finite canvas "
                                   "coordinates, got (" +
                                   repr(d.points[k].x) + ", " + repr(d.points[k].y) + ")");
    for (std::size_t k = 0; k < d.point_count; ++k) {
        const Vec2 p = t.scale * d.points[k] + t.offset;
        if (!(std::abs(p.x) <= kMaxPixelOffset && std::abs(p.y) <= kMaxPixelOffset))
            fail("points", "point " + std::to_string(k) + " (" + repr(d.points[k].x) + ", " +
                               repr(d.points[k].y) + ") maps to pixel (" + repr(p.x) + ", " +
                               repr(p.y) + "); expected within " + repr(kMaxPixelOffset) +
                               " px of the image");
    }
}

// A colour is blended and converted as one F4 (vec4.hpp), its four lanes in single
// instructions.
using detail::F4;
using detail::Int4;

// Each lane to nearest (halves up), 0..255, as one 4-byte pixel.
std::uint32_t to_pixel(F4 v) {
    v = v * 255.0f + 0.5f;
    v = v < 0.0f ? F4{} : v;
    v = v > 255.0f ? F4{} + 255.0f : v;
    const Int4 i = __builtin_convertvector(v, Int4);  // truncated: v >= 0
#if defined(__SSE2__)
    // Two saturating packs, exact for 0..255: 32 to 16 bits, then to 8.
    const __m128i w = _mm_packs_epi32(__m128i(i), __m128i(i));
    return std::uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(w, w)));
#else
    std::uint8_t b[4] = {std::uint8_t(i[0]), std::uint8_t(i[1]), std::uint8_t(i[2]),
                         std::uint8_t(i[3])};
    std::uint32_t word;
    std::memcpy(&word, b, 4);
    return word;
#endif
}

// n copies of one 4-byte pixel: 64 bytes a step, then 16, the last four pixels stored over
// the tail (overlapping what is already written) rather than one by one, so that the many
// runs of a few pixels cost a few stores each and the long ones a store per 16 bytes.
void fill_pixels(std::uint8_t* out, int n, std::uint32_t word) {
    if (n < 4) {
        for (int x = 0; x < n; ++x) std::memcpy(out + 4 * x, &word, 4);
        return;
    }
    const Int4 quad = Int4{} + std::int32_t(word);
    int x = 0;
    for (; x + 16 <= n; x += 16)
        for (int k = 0; k < 64; k += 16) std::memcpy(out + 4 * std::size_t(x) + k, &quad, 16);
    for (; x + 4 <= n; x += 4) std::memcpy(out + 4 * std::size_t(x), &quad, 16);
    if (x < n) std::memcpy(out + 4 * std::size_t(n - 4), &quad, 16);
}

// Whether two colours are the same bits: one compare of 16 bytes, without the branches of
// four float compares (and their NaN cases).
LIANPU_INLINE bool same_bits(F4 u, F4 v) {
    Int4 a, b;
    std::memcpy(&a, &u, sizeof a);
    std::memcpy(&b, &v, sizeof b);
#if defined(__SSE2__)
    return _mm_movemask_epi8(_mm_cmpeq_epi32(__m128i(a), __m128i(b))) == 0xFFFF;
#else
    const Int4 eq = a == b;
    return (eq[0] & eq[1] & eq[2] & eq[3]) != 0;
#endif
}

// Pixels [x0, x1) of a row in one premultiplied colour.
struct Run {
    F4 c;
    int x0, x1;

    // Before a row's first run, so that every run has one before it to merge with: its
    // colour's bits (all set) are no colour that blending makes.
    static Run sentinel() {
        Run s;
        std::memset(&s.c, 0xff, sizeof s.c);
        s.x0 = s.x1 = 0;
        return s;
    }
};

// A row's runs with one layer's spans in that row blended over them (premultiplied colour
// c), into `out`: the spans [first, last) are contiguous, and the runs they overlap are
// split at their ends and blended; the runs outside are copied. Neighbours of bitwise one
// colour are merged (only a saving: merged or not, the bytes are the same).
//
// Under a span of partial coverage (most are one pixel, over one run) the merge is
// branch-free: each step ends at the nearer of the two next ends and advances past
// whichever ended there, where a loop over the runs under each span mispredicted its
// exits. A gap or an opaque span, often long, skips the runs it spans by bisection.
LIANPU_INLINE void blend_spans(const Records<Run>& row, const Span* first, const Span* last, F4 c,
                               Records<Run>& out) {
    const int a = first->x0, b = (last - 1)->x1;
    const Run* const runs = row.data();
    const std::size_t n = row.size();
    std::size_t i = std::size_t(
        std::partition_point(runs + 1, runs + n, [a](const Run& u) { return u.x1 <= a; }) - runs);
    // Every step makes at most one run, and each one ends a run or a span; and one slot
    // beyond, written when a step's run merges.
    out.clear();
    out.reserve_more(n + std::size_t(last - first) + 3);
    Run* const o = out.data();
    std::copy(runs, runs + i, o);  // the sentinel and the runs left of the spans
    std::size_t w = i;
    if (runs[i].x0 < a) o[w++] = Run{runs[i].c, runs[i].x0, a};
    const float alpha = c[3];
    const Span* s = first;
    // The colour of o[w - 1], in a register: read back from memory, just stored, it put a
    // store-to-load forwarding on every step's critical path.
    F4 before = o[w - 1].c;
    const auto put = [&](F4 colour, int x0, int x1) {
        if (same_bits(before, colour)) {
            o[w - 1].x1 = x1;
        } else {
            o[w++] = Run{colour, x0, x1};
            before = colour;
        }
    };
    const bool opaque = alpha == 1.0f;
    for (int x = a; x < b;) {
        if (s->coverage == 0.0f || (opaque && s->coverage == 1.0f)) {
            // A gap between the layer's shapes leaves the runs beneath as they are, and an
            // opaque span replaces them (the blend below gives c, exactly): long spans over
            // many runs, whose ends are found by bisection, not stepped through.
            const int end = s->x1;
            const std::size_t j =
                std::size_t(std::partition_point(runs + i, runs + n,
                                                 [end](const Run& u) { return u.x1 <= end; }) -
                            runs);
            if (s->coverage != 0.0f) {
                put(c, x, end);
            } else {  // the rest of the run holding x, those within, the start of the next
                put(runs[i].c, x, std::min(runs[i].x1, end));
                if (j > i + 1) {
                    std::copy(runs + i + 1, runs + j, o + w);
                    w += j - i - 1;
                    before = runs[j - 1].c;
                }
                if (j > i && j < n && runs[j].x0 < end) put(runs[j].c, runs[j].x0, end);
            }
            x = end;
            i = j;
            ++s;
            continue;
        }
        const Run& u = runs[i];
        const int x1 = std::min(u.x1, s->x1);
        const F4 colour = c * s->coverage + u.c * (1.0f - s->coverage * alpha);
        const bool same = same_bits(before, colour);
        before = colour;  // merged or not, o[w - 1] is now of this colour
        o[w] = Run{colour, x, x1};
        o[w - same].x1 = x1;
        w += !same;
        i += u.x1 == x1;
        s += s->x1 == x1;
        x = x1;
    }
    if (i < n && runs[i].x0 < b) {  // the run reaching past the spans: its rest
        o[w++] = Run{runs[i].c, b, runs[i].x1};
        ++i;
    }
    std::copy(runs + i, runs + n, o + w);
    out.set_size(w + (n - i));
}

}  // namespace

double coverage_from_area(double area, FillRule rule) {
    const double a = std::abs(area);
    if (rule == FillRule::nonzero) return std::min(1.0, a);
    // a mod 2, exactly as fmod but without its call: a - 2k is exact for a in [2k, 2k + 2)
    // (Sterbenz: within a factor of two of 2k when k >= 1).
    const double t = a - 2.0 * std::floor(0.5 * a);
    return t > 1.0 ? 2.0 - t : t;
}

namespace {

// The buffers of one call, kept for the next on the same thread: allocated afresh, their
// pages were faulted in and zeroed by the kernel on every call, about 7 % of the time
// at 1024 px. Past kScratchKeep bytes (a drawing far larger than a makeup) they are freed.
struct Scratch {
    LayerRasterizer layer;
    std::vector<Records<Span>> spans;  // per layer
    Records<Run> row, rebuilt;         // a row's runs, before and after a layer

    void release_if_large() {
        constexpr std::size_t kScratchKeep = std::size_t{16} << 20;
        std::size_t bytes = layer.held_bytes();
        for (const auto& s : spans) bytes += s.capacity() * sizeof(Span);
        bytes += (row.capacity() + rebuilt.capacity()) * sizeof(Run);
        if (bytes <= kScratchKeep) return;
        layer.release();
        spans.clear();
        row = Records<Run>();
        rebuilt = Records<Run>();
    }
};
thread_local Scratch thread_scratch;

// The work of rasterize, compiled twice: for the baseline x86-64 and for CPUs with AVX2,
// chosen at load time. What is inlined into it is compiled for both; the layer's run (the
// cutting and sweeping) and the cutter's emit are forced in, the rest left to the compiler
// (forcing every helper in measured slower). The gain is about 2 % (it was 3 %, mostly
// SSE4.1's single-instruction floor and ceil, before the cutter's floor and ceiling
// became truncations: floor_of, ceil_of). AVX2 without FMA, not lianpu's usual
// x86-64-v3 clone (simd.hpp): fused multiply-adds would round differently, and the two
// clones must give the same bytes.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__ELF__) && !defined(LIANPU_NO_DISPATCH)
__attribute__((target_clones("avx2", "default")))
#endif
void rasterize_checked(const RasterDrawing& d, const RasterTarget& t, Scratch& scratch) {
    // Every layer as spans first (memory grows with the edges, not the image), then the
    // image composited a row at a time in premultiplied float32, so that the layers do
    // not each round to 8 bits and no float image of the whole size is ever held.
    std::vector<Records<Span>>& spans = scratch.spans;
    if (spans.size() < d.layer_count) spans.resize(d.layer_count);
    scratch.layer.set_size(t.width, t.height);
    for (std::size_t l = 0; l < d.layer_count; ++l) {
        spans[l].clear();
        scratch.layer.run(d, t, l, spans[l]);
    }
    std::vector<F4> colours(d.layer_count);
    for (std::size_t l = 0; l < d.layer_count; ++l) {
        const double* c = d.colours + 4 * l;
        colours[l] = F4{float(c[0] * c[3]), float(c[1] * c[3]), float(c[2] * c[3]), float(c[3])};
    }
    F4 bg{0, 0, 0, 0};
    if (t.background) {
        const double a = t.background[3];
        bg = F4{float(t.background[0] * a), float(t.background[1] * a), float(t.background[2] * a),
                float(a)};
    }
    const std::size_t W = std::size_t(t.width);
    if (t.coverage)
        for (std::size_t l = 0; l < d.layer_count; ++l)
            for (const Span* sp = spans[l].data(); sp != spans[l].data() + spans[l].size(); ++sp)
                if (sp->coverage > 0)
                    std::fill_n(t.coverage + (l * t.height + sp->row) * W + sp->x0, sp->x1 - sp->x0,
                                sp->coverage);
    // A row is kept as runs of one colour, not as pixels: a layer's spans split and blend
    // runs, and each run is converted to bytes once, so that the work per pixel is one
    // 4-byte store and the rest grows with the spans (the edges), as cairo's fills do.
    // Runs cover the row, left to right; before them a sentinel, so that every run has
    // one before it to merge with.
    Records<Run>& row = scratch.row;
    Records<Run>& rebuilt = scratch.rebuilt;
    std::vector<std::size_t> cursor(d.layer_count, 0);
    for (int r = 0; r < t.height; ++r) {
        row.clear();
        row.append() = Run::sentinel();
        row.append() = Run{bg, 0, t.width};
        for (std::size_t l = 0; l < d.layer_count; ++l) {
            // Raw pointers: through the Records the compiler reloads the data pointer on
            // every access, as the stores to the runs might alias it.
            const Span* const first = spans[l].data() + cursor[l];
            const Span* last = first;
            const Span* const end = spans[l].data() + spans[l].size();
            while (last != end && last->row == r) ++last;
            if (last == first) continue;
            cursor[l] = std::size_t(last - spans[l].data());
            blend_spans(row, first, last, colours[l], rebuilt);
            std::swap(row, rebuilt);
        }
        std::uint8_t* o = t.image + 4 * W * std::size_t(r);
        for (const Run* run = row.data() + 1; run != row.data() + row.size(); ++run) {
            const float a = run->c[3];
            // Straight colour: divided by alpha (0 stays 0).
            const float div = t.premultiplied || a == 1.0f ? 1.0f : (a > 0 ? 1.0f / a : 0.0f);
            fill_pixels(o + 4 * std::size_t(run->x0), run->x1 - run->x0,
                        to_pixel(run->c * F4{div, div, div, 1.0f}));
        }
    }
    scratch.release_if_large();
}

}  // namespace

void rasterize(const RasterDrawing& d, const RasterTarget& t) {
    check(d, t);
    // The thread's buffers looked up once, here, and passed down: inside the loops the
    // compiler recomputed the address of the thread_local, a call (__tls_get_addr) each time.
    rasterize_checked(d, t, thread_scratch);
}

}  // namespace lianpu
