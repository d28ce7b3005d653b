#include "imagespace/shadow.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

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
// direction, written to out[x + pitch·y] (out may point into a zero-padded grid).
void ComputeSources(const ChannelImage &src, std::vector<float> &d, Source *out, size_t pitch) {
    const int w = src.image.width, h = src.image.height;
    const std::vector<float> &z = DepthOf(src);
    d.resize(src.image.PixelCount());
    for (size_t p = 0; p < d.size(); ++p)
        d[p] = WindowDepth(z[p], src.depthNear, src.depthFar, src.orthographic);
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
            out[size_t(x) + pitch * size_t(y)] = s;
        }
    });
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
    std::vector<float> depth;
    std::vector<Source> sources(src.image.PixelCount());
    ComputeSources(src, depth, sources.data(), size_t(w));
    shade.assign(src.image.PixelCount(), 1.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t p = src.image.Index(x, y);
            if (!(src.image.rgba[p * 4 + 3] > 0.0f)) continue;  // shade 1 where alpha = 0
            double sum = 0.0;
            for (const Tap &t : f.taps) {
                const int sx = x + t.i, sy = y + t.j;
                if (sx < 0 || sx >= w || sy < 0 || sy >= h) continue;  // outside: nothing
                const Source &s = sources[size_t(sx) + size_t(w) * sy];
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
    shade.assign(src.image.PixelCount(), 1.0f);
    if (w == 0 || h == 0) return true;
    ShadowWorkspace local;
    ShadowWorkspace &ws = workspace ? *workspace : local;

    // THE DATA: the sources in a zero-padded grid (so taps need no bounds checks), and per
    // column the rows holding a source (q > 0), with prefix counts: count[y·W + x] is the
    // number of sources in column x above row y.
    // The right margin has room for the eight-lane walk's last group reading past x = W − 1.
    constexpr int kLanes = 8;
    const int pw = w + kSide + kLanes, ph = h + kSide;
    ws.sources.assign(size_t(pw) * ph, Source{});
    const Source *padded = ws.sources.data();
    ComputeSources(src, ws.depth, ws.sources.data() + kRadius + size_t(pw) * kRadius, size_t(pw));
    auto at = [&](int x, int y) -> const Source & {
        return padded[size_t(x + kRadius) + size_t(pw) * size_t(y + kRadius)];
    };
    ws.count.assign(size_t(h + 1) * w, 0);
    std::vector<uint32_t> &count = ws.count;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            count[size_t(y + 1) * w + x] = count[size_t(y) * w + x] + (at(x, y).q > 0.0f ? 1u : 0u);
    std::vector<uint32_t> colStart(size_t(w) + 1, 0), fill(size_t(w), 0);
    for (int x = 0; x < w; ++x) colStart[x + 1] = colStart[x] + count[size_t(h) * w + x];
    ws.rows.resize(colStart[w]);
    std::vector<int> &rows = ws.rows;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (at(x, y).q > 0.0f) rows[colStart[x] + fill[x]++] = y;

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
    // As separate arrays: the dense walk streams through them.
    std::vector<int64_t> nearOffset;
    std::vector<float> nearDirX, nearDirY, nearDist;
    for (const Tap &t : nearest) {
        nearOffset.push_back(t.offset);
        nearDirX.push_back(t.dirX);
        nearDirY.push_back(t.dirY);
        nearDist.push_back(t.wDist);
    }

    // THE SCHEDULE: rows in parallel; along a row the window's source count N slides by
    // one column per pixel. Few sources: visit just them (cost ~50 + N). Many: visit taps
    // nearest first until Σ ≥ 1, which in a dense edge region comes after a few rings.
    // Measured (bench/imagespace_bench.cpp, dome frame 1024², every covered pixel dense,
    // process CPU time on the shared 2-core VM): one pixel at a time, 2.1 ns per tap, 480 ms;
    // eight SSE2 lanes 190 ms. The sparse limit (48) was picked from 48/150/400 on the
    // dome and plate frames (differences of a few per cent).
    constexpr int kSparseLimit = 48;
    constexpr size_t kChunk = 64;
    // The sources again as three planes for the eight-lane walk.
    ws.q.resize(ws.sources.size());
    ws.nx.resize(ws.sources.size());
    ws.ny.resize(ws.sources.size());
    for (size_t i = 0; i < ws.sources.size(); ++i) {
        ws.q[i] = ws.sources[i].q;
        ws.nx[i] = ws.sources[i].nx;
        ws.ny[i] = ws.sources[i].ny;
    }
    const float density = f.density, darkness = params.darkness;
    // chunk[l] += the terms of taps [k0, k1) for the eight pixels whose planes start at q,
    // nx, ny. The SSE2 form does Term's float operations lane by lane (maxps/minps return
    // the same float as Term's comparisons, zeros included), so both forms are identical.
    auto ChunkSum = [&](float *chunk, size_t k0, size_t k1, const float *q, const float *nx,
                        const float *ny) {
#if defined(__SSE2__)
        __m128 acc0 = _mm_setzero_ps(), acc1 = _mm_setzero_ps();
        const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f), c07 = _mm_set1_ps(0.7f),
                     dens = _mm_set1_ps(density);
        for (size_t k = k0; k < k1; ++k) {
            const int64_t o = nearOffset[k];
            const __m128 dx = _mm_set1_ps(nearDirX[k]), dy = _mm_set1_ps(nearDirY[k]),
                         wd = _mm_set1_ps(nearDist[k]);
            for (int half = 0; half < 2; ++half) {
                const int64_t oo = o + 4 * half;
                const __m128 a = _mm_add_ps(_mm_mul_ps(dx, _mm_loadu_ps(nx + oo)),
                                            _mm_mul_ps(dy, _mm_loadu_ps(ny + oo)));
                __m128 wa = _mm_sub_ps(c07, a);
                wa = _mm_min_ps(_mm_max_ps(wa, zero), one);
                const __m128 t =
                    _mm_mul_ps(_mm_mul_ps(_mm_mul_ps(dens, wa), _mm_loadu_ps(q + oo)), wd);
                if (half == 0)
                    acc0 = _mm_add_ps(acc0, t);
                else
                    acc1 = _mm_add_ps(acc1, t);
            }
        }
        _mm_storeu_ps(chunk, acc0);
        _mm_storeu_ps(chunk + 4, acc1);
#else
        for (size_t k = k0; k < k1; ++k) {
            const int64_t o = nearOffset[k];
            for (int l = 0; l < kLanes; ++l)
                chunk[l] += Term(density, nearDirX[k], nearDirY[k], nearDist[k], q[o + l],
                                 nx[o + l], ny[o + l]);
        }
#endif
    };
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
                dense[size_t(x)] = 1;  // done below, eight pixels at a time
                continue;
            }
            shade[p] = Shade(sum, darkness);
        }

        // The dense walk, eight neighbouring pixels at once so every tap reads eight
        // consecutive sources (the loop over lanes vectorises). Taps go nearest first in
        // chunks of kChunk; each chunk is summed in float, then added to the lane's double
        // total, and the walk stops once every dense lane has Σ ≥ 1 (terms are ≥ 0, so the
        // clamped Σ is then exact). A float sum of 64 non-negative terms is within 63·2^−24
        // ≈ 3.8e-6 of its exact value relative to the sum, so the shade stays within
        // 3.8e-6·darkness (plus the double total's negligible rounding) of the literal's.
        const float *qRow = ws.q.data() + size_t(kRadius) + size_t(pw) * size_t(y + kRadius);
        const float *nxRow = ws.nx.data() + (qRow - ws.q.data());
        const float *nyRow = ws.ny.data() + (qRow - ws.q.data());
        for (int x0 = 0; x0 < w; x0 += kLanes) {
            bool any = false;
            for (int l = 0; l < kLanes && x0 + l < w; ++l) any |= dense[size_t(x0 + l)] != 0;
            if (!any) continue;
            double total[kLanes] = {};
            size_t k = 0;
            while (k < nearOffset.size()) {
                float chunk[kLanes] = {};
                const size_t end = std::min(k + kChunk, nearOffset.size());
                ChunkSum(chunk, k, end, qRow + x0, nxRow + x0, nyRow + x0);
                k = end;
                bool done = true;
                for (int l = 0; l < kLanes; ++l) {
                    total[l] += double(chunk[l]);
                    done &= total[l] >= 1.0 || x0 + l >= w || !dense[size_t(x0 + l)];
                }
                if (done) break;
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
