// -fno-trapping-math for this file lets GCC if-convert ChunkSum's clamps into maxps/minps
// and vectorise it. It only permits evaluating operations speculatively (no code here
// reads the floating-point exception flags); every result is the same IEEE float.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-trapping-math")
#endif

#include "imagespace/shadow.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/error.h"
#include "imagespace/image_op.h"

namespace fluoray {

namespace {

// The window: i, j ∈ [−kRadius, kRadius − 1] (50 × 50, as the spec's [−25, 24]).
constexpr int kRadius = 25;
constexpr int kSide = 2 * kRadius;

// One tap (i, j) of the window, with what does not depend on the pixel.
struct Tap {
    int i = 0, j = 0;
    float dirX = 0.0f, dirY = 0.0f;  // δ̂, δ = (i/W, j/H)
    float wDist = 0.0f;              // (i² + j²)^−0.54 · clamp(zoom, 0.4, 3)
    int64_t offset = 0;              // i + j·paddedWidth (fast filter only)
};

using Source = ShadowSource;

// Everything both filters share: the per-pixel sources, the taps in the literal order
// (i outer, j inner, centre left out) and the density.
struct ShadowField {
    int width = 0, height = 0;
    std::vector<Tap> taps;  // 2,499, literal order
    float density = 0.0f;
};

// The term density·w_a·q_nb·w_dist of one tap, in float, in this order of products.
// w_a = (a < −0.3 ? 1 : max(0.7 − a, 0)) is written as clamp(0.7 − a, 0, 1), which is the
// same float for every a: a < −0.3f gives 0.7f − a ≥ 0.7f + 0.3f = 1 (rounding is monotone).
// Branch-free, in the form the vectoriser turns into maxps/minps.
inline float Term(float density, float dirX, float dirY, float wDist, float q, float nx, float ny) {
    const float a = dirX * nx + dirY * ny;
    float wa = 0.7f - a;
    wa = wa > 0.0f ? wa : 0.0f;
    wa = wa < 1.0f ? wa : 1.0f;
    return ((density * wa) * q) * wDist;
}
inline float Term(float density, const Tap &t, const Source &s) {
    return Term(density, t.dirX, t.dirY, t.wDist, s.q, s.nx, s.ny);
}

inline float Shade(double sum, float darkness) {
    const float s = float(std::min(std::max(sum, 0.0), 1.0));
    return Clamp(1.0f - s * darkness, 0.01f, 1.0f);
}

const std::vector<float> &DepthOf(const ChannelImage &src) {
    return src.surfaceDepth.empty() ? src.image.depth : src.surfaceDepth;
}

bool Valid(const ChannelImage &src) {
    const Image &img = src.image;
    return imagespace::WellFormed(img) && DepthOf(src).size() == img.PixelCount();
}

// Step 2: window depth d (into `depth`), its central-difference gradient, strength and
// direction, written as planes q, nx, ny at [x + pitch·y] (they may point into a
// zero-padded grid).
void ComputeSources(const ChannelImage &src, const ShadowParams &params, std::vector<float> &d,
                    float *q, float *nx, float *ny, size_t pitch) {
    const int w = src.image.width, h = src.image.height;
    const std::vector<float> &z = DepthOf(src);
    const float depthFar =
        params.depthRange > 0.0f ? src.depthNear + params.depthRange : src.depthFar;
    d.resize(src.image.PixelCount());
    imagespace::ParallelRows(ROI{0, w, 0, h}, [&](int y) {
        for (size_t p = size_t(w) * y; p < size_t(w) * (y + 1); ++p)
            d[p] = WindowDepth(z[p], src.depthNear, depthFar, src.orthographic);
    });
    const float k = src.orthographic ? 1e6f : 2e10f;
    imagespace::ParallelRows(ROI{0, w, 0, h}, [&](int y) {
        const int ym = std::max(y - 1, 0), yp = std::min(y + 1, h - 1);
        for (int x = 0; x < w; ++x) {
            const int xm = std::max(x - 1, 0), xp = std::min(x + 1, w - 1);
            const float gx = d[size_t(xp) + size_t(w) * y] - d[size_t(xm) + size_t(w) * y];
            const float gy = d[size_t(x) + size_t(w) * yp] - d[size_t(x) + size_t(w) * ym];
            const float g2 = gx * gx + gy * gy;
            Source s;
            s.q = Saturate(g2 * k);
            if (s.q > 0.0f) {
                const float len = std::sqrt(g2);
                s.nx = gx / len;
                s.ny = gy / len;
            }
            const size_t o = size_t(x) + pitch * size_t(y);
            q[o] = s.q;
            nx[o] = s.nx;
            ny[o] = s.ny;
        }
    });
}

// The lanes of the dense walk: neighbouring pixels of a row walked together.
constexpr int kLanes = 16;
constexpr double kInfinityD = __builtin_huge_val();

// The taps [k0, k1) of a list (nearest first, or the edge columns) for the kLanes pixels
// whose source planes start at q, nx, ny, in chunks of kChunk taps: each chunk is summed
// in float, lane by lane (Term's float operations in Term's order; the compiler turns the
// comparisons into maxps/minps, which return the same float, zeros included), then added
// to the lane's double total. With stopEarly the walk ends after the first chunk that
// leaves every lane's total ≥ 1 (lanes that are not walked start at +∞). Returns whether
// every lane is ≥ 1. Cloned per vector width (one AVX-512 register holds the 16 lanes);
// every clone does the same IEEE operations (no contraction: -ffp-contract=off), so
// results do not depend on the machine.
constexpr size_t kChunk = 64;
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
bool LaneWalk(double *total, const int64_t *offset, const float *dirX, const float *dirY,
              const float *dist, size_t k0, size_t k1, const float *q, const float *nx,
              const float *ny, float density, bool stopEarly) {
    // GCC vector extensions: 16 lanes, lowered to whatever registers the clone has.
    typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));
    typedef double Totals __attribute__((vector_size(kLanes * sizeof(double))));
    const Lanes zero = {}, one = zero + 1.0f, c07 = zero + 0.7f, dens = zero + density;
    Totals t;
    std::memcpy(&t, total, sizeof t);
    auto allDone = [&] {
        bool done = true;
        for (int l = 0; l < kLanes; ++l) done &= t[l] >= 1.0;
        return done;
    };
    for (size_t c = k0; c < k1;) {
        const size_t end = std::min(c + kChunk, k1);
        Lanes acc = {};
        for (size_t k = c; k < end; ++k) {
            const int64_t o = offset[k];
            Lanes vq, vnx, vny;  // unaligned loads
            std::memcpy(&vq, q + o, sizeof vq);
            std::memcpy(&vnx, nx + o, sizeof vnx);
            std::memcpy(&vny, ny + o, sizeof vny);
            const Lanes a = dirX[k] * vnx + dirY[k] * vny;
            Lanes wa = c07 - a;
            wa = wa > zero ? wa : zero;
            wa = wa < one ? wa : one;
            acc += ((dens * wa) * vq) * dist[k];
        }
        c = end;
        t += __builtin_convertvector(acc, Totals);
        if (stopEarly && allDone()) break;
    }
    std::memcpy(total, &t, sizeof t);
    return allDone();
}

// The row walk of one pixel (the tail of the dense walk): window rows j in the order of
// `rows`, each row the 48 taps i ∈ [−24, 24) as three 16-wide segments of consecutive
// sources (q, nx, ny point at the pixel's own source). A row's taps that were already
// summed elsewhere (the lane walk's nearest taps, the centre) have wDist = 0 and dir 0,
// so their term is exactly 0. Rows go in groups of kRowGroup; a group's terms are summed
// in float (each lane sequentially, at most 3·kRowGroup terms, then a 4-step tree over
// the 16 lanes: at most 16 roundings, ≤ 16·2^−24 ≈ 9.5e-7 relative to the group's sum)
// and added to the double total, which is returned as soon as it reaches 1 (terms are
// ≥ 0). Term's float operations lane by lane, like ChunkSum; cloned like ChunkSum.
constexpr int kRowTaps = 48, kRowGroup = 4;
struct RowTaps {
    int64_t offset = 0;  // (−24) + j·paddedWidth
    alignas(64) float dirX[kRowTaps] = {}, dirY[kRowTaps] = {}, wDist[kRowTaps] = {};
};

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
__attribute__((target_clones("avx512f", "avx2", "default")))
#endif
double
RowWalk(double total, const RowTaps *rows, int nRows, const float *q, const float *nx,
        const float *ny, float density) {
    typedef float Lanes __attribute__((vector_size(kLanes * sizeof(float))));
    typedef int Index __attribute__((vector_size(kLanes * sizeof(int))));
    // A lane permutation: GCC spells it __builtin_shuffle(v, mask), clang (the fuzzing
    // build) __builtin_shufflevector(v, v, lanes...); the same operation either way.
#if defined(__clang__)
#define FLUORAY_PERMUTE(v, ...) __builtin_shufflevector(v, v, __VA_ARGS__)
#else
#define FLUORAY_PERMUTE(v, ...) __builtin_shuffle(v, Index{__VA_ARGS__})
#endif
    const Lanes zero = {}, one = zero + 1.0f, c07 = zero + 0.7f, dens = zero + density;
    for (int r0 = 0; r0 < nRows; r0 += kRowGroup) {
        const int r1 = std::min(r0 + kRowGroup, nRows);
        Lanes acc = {};
        for (int r = r0; r < r1; ++r) {
            const RowTaps &t = rows[r];
            for (int seg = 0; seg < kRowTaps; seg += kLanes) {
                const int64_t o = t.offset + seg;
                Lanes vq, vnx, vny, dx, dy, wd;
                std::memcpy(&vq, q + o, sizeof vq);
                std::memcpy(&vnx, nx + o, sizeof vnx);
                std::memcpy(&vny, ny + o, sizeof vny);
                std::memcpy(&dx, t.dirX + seg, sizeof dx);
                std::memcpy(&dy, t.dirY + seg, sizeof dy);
                std::memcpy(&wd, t.wDist + seg, sizeof wd);
                const Lanes a = dx * vnx + dy * vny;
                Lanes wa = c07 - a;
                wa = wa > zero ? wa : zero;
                wa = wa < one ? wa : one;
                acc += ((dens * wa) * vq) * wd;
            }
        }
        // The tree: halves, quarters, eighths, pairs (same operations in every clone).
        acc += FLUORAY_PERMUTE(acc, 8, 9, 10, 11, 12, 13, 14, 15, 0, 1, 2, 3, 4, 5, 6, 7);
        acc += FLUORAY_PERMUTE(acc, 4, 5, 6, 7, 0, 1, 2, 3, 12, 13, 14, 15, 8, 9, 10, 11);
        acc += FLUORAY_PERMUTE(acc, 2, 3, 0, 1, 6, 7, 4, 5, 10, 11, 8, 9, 14, 15, 12, 13);
        acc += FLUORAY_PERMUTE(acc, 1, 0, 3, 2, 5, 4, 7, 6, 9, 8, 11, 10, 13, 12, 15, 14);
        total += double(acc[0]);
        if (total >= 1.0) break;
    }
    return total;
}

ShadowField MakeField(const ChannelImage &src, const ShadowParams &params) {
    ShadowField f;
    const int w = src.image.width, h = src.image.height;
    f.width = w;
    f.height = h;

    // Step 3's pixel-independent factors.
    const float zoomW = Clamp(params.zoom, 0.4f, 3.0f);
    f.density = Clamp(0.02f + 0.015f * (3.0f - params.zoom), 0.02f, 0.05f);
    f.taps.reserve(kSide * kSide - 1);
    for (int i = -kRadius; i < kRadius; ++i)
        for (int j = -kRadius; j < kRadius; ++j) {
            if (i == 0 && j == 0) continue;  // infinite distance weight: excluded
            Tap t;
            t.i = i;
            t.j = j;
            const float dx = float(i) / float(w), dy = float(j) / float(h);
            const float len = std::sqrt(dx * dx + dy * dy);
            t.dirX = dx / len;
            t.dirY = dy / len;
            t.wDist = std::pow(float(i * i + j * j), -0.54f) * zoomW;
            f.taps.push_back(t);
        }
    return f;
}

}  // namespace

float WindowDepth(float z, float depthNear, float depthFar, bool orthographic) {
    if (!(z < kInfinity) || !(depthFar > depthNear)) return 1.0f;  // no sample, or no range
    float d;
    if (orthographic) {
        d = (z - depthNear) / (depthFar - depthNear);
    } else {
        if (!(z > 0.0f)) return 0.0f;  // at or behind the eye: the near end of the buffer
        d = (depthFar * (z - depthNear)) / (z * (depthFar - depthNear));
    }
    return d == d ? Saturate(d) : 1.0f;
}

bool ShadowLiteral(std::vector<float> &shade, const ChannelImage &src, const ShadowParams &params) {
    if (!Valid(src)) return false;
    const ShadowField f = MakeField(src, params);
    const int w = f.width, h = f.height;
    std::vector<float> depth, q(src.image.PixelCount()), nx(q.size()), ny(q.size());
    ComputeSources(src, params, depth, q.data(), nx.data(), ny.data(), size_t(w));
    shade.assign(src.image.PixelCount(), 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t p = src.image.Index(x, y);
            if (!(src.image.rgba[p * 4 + 3] > 0.0f)) continue;  // shade 1 where alpha = 0
            double sum = 0.0;
            for (const Tap &t : f.taps) {
                const int sx = x + t.i, sy = y + t.j;
                if (sx < 0 || sx >= w || sy < 0 || sy >= h) continue;  // outside: nothing
                const size_t o = size_t(sx) + size_t(w) * sy;
                const Source s{q[o], nx[o], ny[o]};
                if (s.q == 0.0f) continue;  // term 0
                sum += double(Term(f.density, t, s));
            }
            shade[p] = Shade(sum, params.darkness);
        }
    return true;
}

bool Shadow(std::vector<float> &shade, const ChannelImage &src, const ShadowParams &params,
            ShadowWorkspace *workspace) {
    if (!Valid(src)) return false;
    ShadowField f = MakeField(src, params);
    const int w = f.width, h = f.height;
    shade.resize(src.image.PixelCount());
    imagespace::ParallelRows(ROI{0, w, 0, h}, [&](int y) {
        std::fill(shade.begin() + ptrdiff_t(w) * y, shade.begin() + ptrdiff_t(w) * (y + 1), 1.0f);
    });
    if (w == 0 || h == 0) return true;
    ShadowWorkspace local;
    ShadowWorkspace &ws = workspace ? *workspace : local;

    // THE DATA: the sources as three planes q, nx, ny in a zero-padded grid (so taps need
    // no bounds checks), and per column the rows holding a source (q > 0), with prefix
    // counts: count[y·W + x] is the number of sources in column x above row y.
    // The right margin has room for the lanes of the dense walk's last group reading past
    // x = W − 1. Only the margins are cleared: ComputeSources writes every inner element.
    const int pw = w + kSide + kLanes, ph = h + kSide;
    const size_t padded = size_t(pw) * ph, inner = size_t(kRadius) + size_t(pw) * kRadius;
    for (std::vector<float> *plane : {&ws.q, &ws.nx, &ws.ny}) {
        plane->resize(padded);
        float *pl = plane->data();
        std::fill(pl, pl + inner, 0.0f);  // top margin and the first row's left margin
        for (int y = 0; y < h; ++y)       // right margin of row y and left margin of y + 1
            std::fill(pl + inner + size_t(pw) * y + w, pl + inner + size_t(pw) * (y + 1), 0.0f);
        std::fill(pl + inner + size_t(pw) * h, pl + padded, 0.0f);  // bottom margin
    }
    ComputeSources(src, params, ws.depth, ws.q.data() + inner, ws.nx.data() + inner,
                   ws.ny.data() + inner, size_t(pw));
    auto at = [&](int x, int y) -> Source {
        const size_t o = inner + size_t(x) + size_t(pw) * size_t(y);
        return Source{ws.q[o], ws.nx[o], ws.ny[o]};
    };
    // Columns are independent: both passes run over blocks of kColumnBlock columns in
    // parallel (each block walks the rows top to bottom).
    constexpr int kColumnBlock = 64;
    const int64_t columnBlocks = (w + kColumnBlock - 1) / kColumnBlock;
    ws.count.resize(size_t(h + 1) * w);
    std::vector<uint32_t> &count = ws.count;
    std::fill(count.begin(), count.begin() + w, 0u);
    ParallelFor(columnBlocks, [&](int64_t b) {
        const int xa = int(b) * kColumnBlock, xb = std::min(xa + kColumnBlock, w);
        for (int y = 0; y < h; ++y)
            for (int x = xa; x < xb; ++x)
                count[size_t(y + 1) * w + x] =
                    count[size_t(y) * w + x] + (at(x, y).q > 0.0f ? 1u : 0u);
    });
    std::vector<uint32_t> colStart(size_t(w) + 1, 0);
    for (int x = 0; x < w; ++x) colStart[x + 1] = colStart[x] + count[size_t(h) * w + x];
    ws.rows.resize(colStart[w]);
    std::vector<int> &rows = ws.rows;
    ParallelFor(columnBlocks, [&](int64_t b) {
        const int xa = int(b) * kColumnBlock, xb = std::min(xa + kColumnBlock, w);
        uint32_t fill[kColumnBlock] = {};
        for (int y = 0; y < h; ++y)
            for (int x = xa; x < xb; ++x)
                if (at(x, y).q > 0.0f) rows[colStart[x] + fill[x - xa]++] = y;
    });

    // The taps indexed by (i, j) for the sparse walk, and sorted nearest first (ties in
    // the literal order) for the dense walk.
    std::vector<Tap> byIndex(size_t(kSide) * kSide);
    for (Tap &t : f.taps) {
        t.offset = int64_t(t.i) + int64_t(t.j) * pw;
        byIndex[size_t(t.i + kRadius) * kSide + size_t(t.j + kRadius)] = t;
    }
    std::vector<Tap> nearest = f.taps;
    std::stable_sort(nearest.begin(), nearest.end(), [](const Tap &a, const Tap &b) {
        return a.i * a.i + a.j * a.j < b.i * b.i + b.j * b.j;
    });
    // The dense walk's three tap sets, which together hold every tap once:
    // (1) the kLaneTaps nearest, walked by 16 neighbouring pixels at once (ChunkSum);
    // (2) the window's two edge columns i = −25 and i = 24 (not among the nearest), also
    //     16 pixels at once; (3) the rest, rows i ∈ [−24, 24) per pixel (RowWalk), rows
    //     nearest first (j = 0, −1, 1, −2, …), the taps of (1) and the centre zeroed.
    constexpr size_t kLaneTaps = 256;
    constexpr int kRowWalkLanes = 4;  // at most this many slow lanes take the row walk
    std::vector<uint8_t> inLanes(size_t(kSide) * kSide, 0);
    auto slot = [](int i, int j) { return size_t(i + kRadius) * kSide + size_t(j + kRadius); };
    std::vector<int64_t> nearOffset, edgeOffset;
    std::vector<float> nearDirX, nearDirY, nearDist, edgeDirX, edgeDirY, edgeDist;
    for (size_t k = 0; k < nearest.size(); ++k) {
        const Tap &t = nearest[k];
        if (k < kLaneTaps) inLanes[slot(t.i, t.j)] = 1;
        nearOffset.push_back(t.offset);
        nearDirX.push_back(t.dirX);
        nearDirY.push_back(t.dirY);
        nearDist.push_back(t.wDist);
    }
    for (int i : {-kRadius, kRadius - 1})
        for (int j = -kRadius; j < kRadius; ++j) {
            const Tap &t = byIndex[slot(i, j)];
            if (inLanes[slot(i, j)]) continue;
            inLanes[slot(i, j)] = 1;
            edgeOffset.push_back(t.offset);
            edgeDirX.push_back(t.dirX);
            edgeDirY.push_back(t.dirY);
            edgeDist.push_back(t.wDist);
        }
    std::vector<RowTaps> rowTaps;
    for (int step = 0; step < kSide; ++step) {
        const int j = (step & 1) ? -(step + 1) / 2 : step / 2;  // 0, −1, 1, −2, 2, …, −25
        RowTaps rt;
        rt.offset = int64_t(-kRowTaps / 2) + int64_t(j) * pw;
        for (int m = 0; m < kRowTaps; ++m) {
            const int i = m - kRowTaps / 2;
            if ((i == 0 && j == 0) || inLanes[slot(i, j)]) continue;  // term 0 here
            const Tap &t = byIndex[slot(i, j)];
            rt.dirX[m] = t.dirX;
            rt.dirY[m] = t.dirY;
            rt.wDist[m] = t.wDist;
        }
        rowTaps.push_back(rt);
    }

    // THE SCHEDULE: rows in parallel; along a row the window's source count N slides by
    // one column per pixel. Few sources: visit just them (cost ~50 + N). Many: visit taps
    // nearest first until Σ ≥ 1, which in a dense edge region comes after a few rings.
    // Measured (bench/imagespace_bench.cpp, dome frame 1024², every covered pixel dense,
    // process CPU time on the shared 2-core VM): one pixel at a time, 2.1 ns per tap, 480 ms;
    // eight SSE2 lanes 190 ms; 16 lanes (AVX-512 clone) and the planes written directly
    // (no 14 MB array of structs per call) 46 ms, flat plates 308 → 158 ms. The sparse limit (48)
    // was picked from 48/150/400 on the dome and plate frames (differences of a few per cent).
    constexpr int kSparseLimit = 48;
    const float density = f.density, darkness = params.darkness;
    imagespace::ParallelRows(ROI{0, w, 0, h}, [&](int y) {
        const int y0 = std::max(y - kRadius, 0), y1 = std::min(y + kRadius, h);
        const uint32_t *c0 = &count[size_t(y0) * w], *c1 = &count[size_t(y1) * w];
        auto columnCount = [&](int sx) -> int {
            return (sx < 0 || sx >= w) ? 0 : int(c1[sx] - c0[sx]);
        };
        std::vector<uint8_t> dense(size_t(w), 0);
        int n = 0;  // sources in columns [x − 25, x + 25) and rows [y0, y1)
        for (int sx = -kRadius; sx < kRadius; ++sx) n += columnCount(sx);
        for (int x = 0; x < w; ++x) {
            if (x > 0) n += columnCount(x + kRadius - 1) - columnCount(x - kRadius - 1);
            const size_t p = size_t(x) + size_t(w) * y;
            if (n == 0 || !(src.image.rgba[p * 4 + 3] > 0.0f)) continue;  // shade stays 1
            double sum = 0.0;
            if (n <= kSparseLimit) {
                // Columns ascending, rows ascending: the literal's (i, j) order exactly.
                const int xa = std::max(x - kRadius, 0), xb = std::min(x + kRadius, w);
                for (int sx = xa; sx < xb && sum < 1.0; ++sx) {
                    const uint32_t k0 = colStart[sx] + c0[sx], k1 = colStart[sx] + c1[sx];
                    const int i = sx - x;
                    for (uint32_t k = k0; k < k1; ++k) {
                        const int j = rows[k] - y;
                        if (i == 0 && j == 0) continue;
                        const Tap &t = byIndex[size_t(i + kRadius) * kSide + size_t(j + kRadius)];
                        sum += double(Term(density, t, at(sx, rows[k])));
                    }
                }
            } else {
                dense[size_t(x)] = 1;  // done below, kLanes pixels at a time
                continue;
            }
            shade[p] = Shade(sum, darkness);
        }

        // The dense walk. First kLanes neighbouring pixels at once, so every tap reads
        // kLanes consecutive sources (ChunkSum's loop over lanes vectorises): the nearest
        // kLaneTaps taps in chunks of kChunk, each chunk summed in float, then added to
        // the lane's double total. Most pixels of a dense region reach Σ ≥ 1 there (terms
        // are ≥ 0, so the clamped Σ is then exact). Lanes still below 1 take the edge
        // columns (16 at once) and then their own row walk, which stops as soon as that
        // pixel's Σ reaches 1: one slow pixel no longer drags its 15 neighbours through all
        // 2,499 taps. A float sum of ≤ 64 non-negative terms is within 63·2^−24 ≈ 3.8e-6
        // of its exact value relative to the sum (RowWalk's groups: 16·2^−24), so the
        // shade stays within 3.8e-6·darkness (plus the double total's negligible rounding)
        // of the literal's.
        const float *qRow = ws.q.data() + size_t(kRadius) + size_t(pw) * size_t(y + kRadius);
        const float *nxRow = ws.nx.data() + (qRow - ws.q.data());
        const float *nyRow = ws.ny.data() + (qRow - ws.q.data());
        for (int x0 = 0; x0 < w; x0 += kLanes) {
            bool any = false;
            for (int l = 0; l < kLanes && x0 + l < w; ++l) any |= dense[size_t(x0 + l)] != 0;
            if (!any) continue;
            // Lanes that are not walked (not dense, or past the row's end) start at +∞.
            alignas(64) double total[kLanes];
            for (int l = 0; l < kLanes; ++l)
                total[l] = x0 + l < w && dense[size_t(x0 + l)] ? 0.0 : kInfinityD;
            auto lanes = [&](const std::vector<int64_t> &off, const std::vector<float> &dx,
                             const std::vector<float> &dy, const std::vector<float> &wd,
                             size_t from, size_t to, bool stopEarly) {
                return LaneWalk(total, off.data(), dx.data(), dy.data(), wd.data(), from, to,
                                qRow + x0, nxRow + x0, nyRow + x0, density, stopEarly);
            };
            if (!lanes(nearOffset, nearDirX, nearDirY, nearDist, 0, kLaneTaps, true)) {
                int slow = 0;
                for (int l = 0; l < kLanes; ++l) slow += total[l] < 1.0;
                if (slow > kRowWalkLanes) {
                    // Many lanes below 1: the rest of the nearest-first list, 16 at once.
                    lanes(nearOffset, nearDirX, nearDirY, nearDist, kLaneTaps, nearOffset.size(),
                          true);
                } else {
                    lanes(edgeOffset, edgeDirX, edgeDirY, edgeDist, 0, edgeOffset.size(), false);
                    for (int l = 0; l < kLanes; ++l)
                        if (total[l] < 1.0)
                            total[l] =
                                RowWalk(total[l], rowTaps.data(), int(rowTaps.size()),
                                        qRow + x0 + l, nxRow + x0 + l, nyRow + x0 + l, density);
                }
            }
            for (int l = 0; l < kLanes && x0 + l < w; ++l)
                if (dense[size_t(x0 + l)])
                    shade[size_t(x0 + l) + size_t(w) * y] = Shade(total[l], darkness);
        }
    });
    return true;
}

bool ApplyShade(Image &dst, const Image &src, const std::vector<float> &shade, ROI roi) {
    if (!imagespace::WellFormed(src) || shade.size() != src.PixelCount()) return false;
    imagespace::PrepareDst(dst, src);
    const ROI r = imagespace::ClipRoi(roi, src.width, src.height);
    imagespace::ParallelRows(r, [&](int y) {
        for (int x = r.x0; x < r.x1; ++x) {
            const size_t i = src.Index(x, y);
            const float s = shade[i];
            glm::vec4 c = src.Pixel(x, y);
            dst.SetPixel(x, y, glm::vec4(c.r * s, c.g * s, c.b * s, c.a));
            dst.depth[i] = src.depth[i];
        }
    });
    return true;
}

bool ShadowOverlay(Image &dst, const ChannelImage &src, const ShadowParams &params, ROI roi) {
    std::vector<float> shade;
    if (!Shadow(shade, src, params)) return false;
    return ApplyShade(dst, src.image, shade, roi);
}

Image ShadowOverlay(const ChannelImage &src, const ShadowParams &params) {
    Image dst;
    if (!ShadowOverlay(dst, src, params)) throw Error("ShadowOverlay: depth buffer size differs");
    return dst;
}

}  // namespace fluoray
