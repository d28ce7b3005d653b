#include "raymarch/primary_raster.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "core/parallel.h"
#include "core/target_clones.h"
#include "raymarch/raster_build.h"

namespace fluoray {

namespace {

constexpr int kFractionBits = 16;
constexpr int64_t kOne = int64_t(1) << kFractionBits;  // one pixel
constexpr int64_t kHalf = kOne / 2;                    // pixel centres at i·kOne + kHalf
constexpr int kBinSize = 16;                           // pixels, the tile size of a frame
// How many triangles ahead Crossings prefetches a bin's vertex indices and vertices.
constexpr uint32_t kPrefetchIndices = 16, kPrefetchVertices = 8;
// Within ±2^29 (8192 pixels) the edge functions fit int64; beyond, __int128 does; past
// 2^40 pixels the raster declines the view.
constexpr int64_t kInt64Range = int64_t(1) << 29;
constexpr double kMaxPixels = double(int64_t(1) << 40);

// Pixel indices whose centres lie in [lo, hi] (fixed point): [first, last]. (C++20's
// >> on a negative value is the floor division by 2^kFractionBits.)
FLUORAY_ALWAYS_INLINE inline void CentreRange(int64_t lo, int64_t hi, int64_t *first,
                                              int64_t *last) {
    *first = (lo - kHalf + kOne - 1) >> kFractionBits;
    *last = (hi - kHalf) >> kFractionBits;
}

}  // namespace

PrimaryRaster::PrimaryRaster(const std::vector<RasterMesh> &meshes, const Camera &camera)
    : camera_(camera), meshes_(meshes) {
    if (!Supports(camera) || camera.width <= 0 || camera.height <= 0) {
        valid_ = false;
        return;
    }
    // 1. Every vertex into pixel space once (shared vertices, identical positions: the
    // same fixed-point coordinates for every triangle that uses them), in SIMD
    // (raster_build.h: the same double operations).
    const double sx = 0.5 * camera.width / camera.HalfWidth();
    const double sy = 0.5 * camera.height / camera.halfHeight;
    vertices_.resize(meshes_.size());
    bool inRange = true;
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
    static_assert(sizeof(Vertex) == 3 * sizeof(int64_t) && offsetof(Vertex, y) == sizeof(int64_t));
    Projection2D projection{};
    for (int k = 0; k < 3; ++k) {
        projection.position[k] = camera.position[k], projection.right[k] = camera.right[k];
        projection.down[k] = camera.down[k], projection.forward[k] = camera.forward[k];
    }
    projection.scaleX = sx, projection.scaleY = sy;
    projection.centreX = 0.5 * camera.width, projection.centreY = 0.5 * camera.height;
    projection.one = double(kOne);
    projection.maxPixels = kMaxPixels, projection.int64Range = kInt64Range;
    for (size_t m = 0; m < meshes_.size(); ++m) {
        const RasterMesh &mesh = meshes_[m];
        // (Not zeroed first: every entry is written, and a view with any vertex out of
        // range reads none.)
        vertices_[m] = std::make_unique_for_overwrite<Vertex[]>(mesh.vertexCount);
        Vertex *out = vertices_[m].get();
        const int64_t chunk = 1 << 16;
        const int64_t chunks = (int64_t(mesh.vertexCount) + chunk - 1) / chunk;
        std::vector<char> ok(size_t(chunks), 1), small(size_t(chunks), 1);
        ParallelFor(chunks, [&](int64_t c) FLUORAY_TARGET_CLONES {
            const size_t end = std::min(mesh.vertexCount, size_t((c + 1) * chunk));
            // Most in SIMD, the last few (under a vector's length) in scalar code.
            bool inside = true, near = true;
            const size_t done = ProjectVertices(
                &mesh.positions[size_t(c * chunk)].x, end - size_t(c * chunk), projection,
                reinterpret_cast<int64_t *>(out + c * chunk), &inside, &near);
            if (!inside) ok[size_t(c)] = 0;
            if (!near) small[size_t(c)] = 0;
            for (size_t i = size_t(c * chunk) + done; i < end; ++i) {
                const glm::dvec3 q = glm::dvec3(mesh.positions[i]) - camera.position;
                const double x = (glm::dot(q, camera.right) * sx + 0.5 * camera.width);
                const double y = (glm::dot(q, camera.down) * sy + 0.5 * camera.height);
                if (!(std::fabs(x) < kMaxPixels && std::fabs(y) < kMaxPixels)) {
                    ok[size_t(c)] = 0;
                    continue;
                }
                out[i] = Vertex{RoundHalfAway(x * double(kOne)), RoundHalfAway(y * double(kOne)),
                                glm::dot(q, camera.forward)};
                if (!(std::llabs(out[i].x) < kInt64Range && std::llabs(out[i].y) < kInt64Range))
                    small[size_t(c)] = 0;
            }
        });
        for (char k : ok) inRange = inRange && k;
        for (char k : small) small_ = small_ && k;
    }
    if (!inRange) {
        valid_ = false;
        return;
    }
    small_ = small_ && int64_t(camera.width) * kOne < kInt64Range &&
             int64_t(camera.height) * kOne < kInt64Range;

    // 2. Bin every triangle into the bins its pixel centres fall in: counts (each
    // triangle's bin range made in SIMD and kept on the way), then the triangles by bin.
    binsX_ = (camera.width + kBinSize - 1) / kBinSize;
    binsY_ = (camera.height + kBinSize - 1) / kBinSize;
    // (16-bit bin coordinates: half the bytes to write and read again of 32-bit ones.)
    if (binsX_ > INT16_MAX || binsY_ > INT16_MAX) {
        valid_ = false;
        return;
    }
    struct BinRange {
        int16_t x0, x1, y0, y1;  // inclusive; x0 > x1: no pixel centre
    };
    auto binRange = [&](const Vertex *v, glm::uvec3 t) FLUORAY_ALWAYS_INLINE {
        const Vertex &a = v[t.x], &b = v[t.y], &d = v[t.z];
        int64_t x0, x1, y0, y1;
        CentreRange(std::min({a.x, b.x, d.x}), std::max({a.x, b.x, d.x}), &x0, &x1);
        CentreRange(std::min({a.y, b.y, d.y}), std::max({a.y, b.y, d.y}), &y0, &y1);
        x0 = std::max<int64_t>(x0, 0), y0 = std::max<int64_t>(y0, 0);
        x1 = std::min<int64_t>(x1, camera.width - 1);
        y1 = std::min<int64_t>(y1, camera.height - 1);
        if (x0 > x1 || y0 > y1) return BinRange{1, 0, 1, 0};
        return BinRange{int16_t(x0 / kBinSize), int16_t(x1 / kBinSize), int16_t(y0 / kBinSize),
                        int16_t(y1 / kBinSize)};
    };
    // The ranges as TriangleBins packs them (raster_build.h: BinRange's bytes, x0 in the
    // low bits).
    static_assert(sizeof(BinRange) == sizeof(uint64_t) &&
                  std::endian::native == std::endian::little);
    auto unpack = [](uint64_t packed) FLUORAY_ALWAYS_INLINE {
        BinRange r;
        std::memcpy(&r, &packed, sizeof r);
        return r;
    };
    std::vector<std::unique_ptr<uint64_t[]>> ranges(meshes_.size());  // every entry written
    for (size_t m = 0; m < meshes_.size(); ++m)
        ranges[m] = std::make_unique_for_overwrite<uint64_t[]>(meshes_[m].triangleCount);
    // TriangleBins reads the triangles' indices and the vertices' x, y as arrays.
    static_assert(sizeof(glm::uvec3) == 3 * sizeof(uint32_t));
    const BinGrid grid{kOne, kHalf, camera.width - 1, camera.height - 1};
    // Counts and fill in parallel over K slices of the triangles (in mesh order): slice
    // k's triangles of bin b go after those of slices < k, so every bin lists its
    // triangles in mesh order whatever the thread count. The count pass makes the bin
    // ranges (makeRanges), the fill pass reads them.
    const size_t bins = size_t(binsX_) * binsY_;
    std::vector<size_t> meshStart(meshes_.size() + 1, 0);
    for (size_t m = 0; m < meshes_.size(); ++m)
        meshStart[m + 1] = meshStart[m] + meshes_[m].triangleCount;
    const size_t total = meshStart.back();
    const int64_t slices = std::clamp<int64_t>(int64_t(total >> 16), 1, 16);
    const size_t binsX = size_t(binsX_);  // (a local: the uint32 counts may alias an int member)
    auto forSlice = [&](int64_t k, bool makeRanges, auto &&body) FLUORAY_ALWAYS_INLINE {
        const size_t g0 = total * size_t(k) / size_t(slices);
        const size_t g1 = total * size_t(k + 1) / size_t(slices);
        for (size_t m = 0; m < meshes_.size(); ++m) {
            const size_t i0 = std::max(g0, meshStart[m]) - meshStart[m];
            const size_t i1 = std::min(g1, meshStart[m + 1]);
            const Vertex *v = vertices_[m].get();
            if (makeRanges && i0 + meshStart[m] < i1) {
                // Most in SIMD, the last few (under a vector's length) in scalar code.
                const size_t n = i1 - meshStart[m] - i0;
                const size_t done =
                    TriangleBins(reinterpret_cast<const uint32_t *>(meshes_[m].triangles + i0), n,
                                 reinterpret_cast<const int64_t *>(v), grid, &ranges[m][i0]);
                for (size_t i = i0 + done; i < i0 + n; ++i) {
                    const BinRange r = binRange(v, meshes_[m].triangles[i]);
                    std::memcpy(&ranges[m][i], &r, sizeof r);
                }
            }
            for (size_t i = i0; i + meshStart[m] < i1; ++i) {
                const BinRange r = unpack(ranges[m][i]);
                const Triangle t{uint32_t(m), uint32_t(i)};
                // Most triangles lie in one bin: that case without the loops' branches.
                if (r.x0 == r.x1 && r.y0 == r.y1) {
                    body(size_t(r.y0) * binsX + size_t(r.x0), t);
                    continue;
                }
                for (int by = r.y0; by <= r.y1; ++by)
                    for (int bx = r.x0; bx <= r.x1; ++bx) body(size_t(by) * binsX + size_t(bx), t);
            }
        }
    };
    std::vector<uint32_t> counts(size_t(slices) * bins, 0);
    ParallelFor(slices, [&](int64_t k) FLUORAY_TARGET_CLONES {
        uint32_t *c = &counts[size_t(k) * bins];
        forSlice(k, true, [&](size_t bin, Triangle) FLUORAY_ALWAYS_INLINE { ++c[bin]; });
    });
    // counts[k·bins + b] becomes slice k's first place in bin b.
    binStart_.assign(bins + 1, 0);
    uint32_t place = 0;
    for (size_t b = 0; b < bins; ++b) {
        binStart_[b] = place;
        for (int64_t k = 0; k < slices; ++k) {
            const uint32_t n = counts[size_t(k) * bins + b];
            counts[size_t(k) * bins + b] = place;
            place += n;
        }
    }
    binStart_[bins] = place;
    binTriangles_ = std::make_unique_for_overwrite<Triangle[]>(place);  // every entry written
    ParallelFor(slices, [&](int64_t k) FLUORAY_TARGET_CLONES {
        uint32_t *next = &counts[size_t(k) * bins];
        forSlice(k, false, [&](size_t bin, Triangle t) FLUORAY_ALWAYS_INLINE {
            binTriangles_[next[bin]++] = t;
        });
    });
}

bool PrimaryRaster::Matches(const Camera &c) const {
    const Camera &r = camera_;
    return c.projection == r.projection && c.width == r.width && c.height == r.height &&
           c.position == r.position && c.right == r.right && c.down == r.down &&
           c.forward == r.forward && c.halfHeight == r.halfHeight;
}

FLUORAY_TARGET_CLONES void PrimaryRaster::Crossings(ROI tile, TileCrossings *out) const {
    const size_t pixels = size_t(tile.Width()) * size_t(tile.Height());
    out->count.assign(pixels, 0);
    out->slots.resize(pixels * TileCrossings::kSlots);  // (only the counted ones are read)
    out->overflow.clear();
    out->overflowPixels.clear();
    out->grouped = false;
    if (!valid_) return;
    // 1. Every crossing of the tile's bins into its pixel's slots, in raster order.
    for (int by = tile.y0 / kBinSize; by * kBinSize < tile.y1; ++by)
        for (int bx = tile.x0 / kBinSize; bx * kBinSize < tile.x1; ++bx) {
            // The pixels of this bin that lie in the tile.
            const ROI region{
                std::max(tile.x0, bx * kBinSize), std::min(tile.x1, (bx + 1) * kBinSize),
                std::max(tile.y0, by * kBinSize), std::min(tile.y1, (by + 1) * kBinSize)};
            const size_t b = size_t(by) * binsX_ + bx;
            const uint32_t k0 = binStart_[b], k1 = binStart_[b + 1];
            for (uint32_t k = k0; k < k1; ++k) {
                // The raster waits on memory (a bin's triangles and vertices are scattered
                // over the meshes' arrays): fetch the vertices a few triangles ahead, and
                // the triangles' indices further ahead.
                if (k + kPrefetchIndices < k1) {
                    const Triangle &ahead = binTriangles_[k + kPrefetchIndices];
                    __builtin_prefetch(&meshes_[ahead.mesh].triangles[ahead.primitive]);
                }
                if (k + kPrefetchVertices < k1) {
                    const Triangle &ahead = binTriangles_[k + kPrefetchVertices];
                    const glm::uvec3 idx = meshes_[ahead.mesh].triangles[ahead.primitive];
                    const Vertex *v = vertices_[ahead.mesh].get();
                    __builtin_prefetch(&v[idx.x]);
                    __builtin_prefetch(&v[idx.y]);
                    __builtin_prefetch(&v[idx.z]);
                    const glm::vec3 *shading = meshes_[ahead.mesh].normals
                                                   ? meshes_[ahead.mesh].normals
                                                   : meshes_[ahead.mesh].positions;
                    __builtin_prefetch(&shading[idx.x]);
                    __builtin_prefetch(&shading[idx.y]);
                    __builtin_prefetch(&shading[idx.z]);
                }
                const Triangle &tri = binTriangles_[k];
                if (small_)
                    RasterizeTriangle<int64_t>(tri, region, tile, out);
                else
                    RasterizeTriangle<__int128>(tri, region, tile, out);
            }
        }
    if (out->overflow.empty()) return;
    // 2. Some pixel has more crossings than slots: every pixel's grouped in one buffer,
    // its slots first, then its overflow in raster order.
    out->start.resize(pixels);
    uint32_t place = 0;
    for (size_t i = 0; i < pixels; ++i) {
        out->start[i] = place;
        place += out->count[i];
    }
    out->crossings.resize(place);
    for (size_t i = 0; i < pixels; ++i) {
        const size_t kept = std::min<size_t>(out->count[i], TileCrossings::kSlots);
        std::copy_n(out->slots.data() + i * TileCrossings::kSlots, kept,
                    out->crossings.data() + out->start[i]);
    }
    // Pixel i's overflow goes after its kSlots, in raster order.
    out->next.assign(pixels, uint32_t(TileCrossings::kSlots));
    for (size_t k = 0; k < out->overflow.size(); ++k) {
        const uint32_t i = out->overflowPixels[k];
        out->crossings[out->start[i] + out->next[i]++] = out->overflow[k];
    }
    out->grouped = true;
}

template <typename Int>
void PrimaryRaster::RasterizeTriangle(const Triangle &tri, ROI region, ROI tile,
                                      TileCrossings *out) const {
    const RasterMesh &mesh = meshes_[tri.mesh];
    const glm::uvec3 idx = mesh.triangles[tri.primitive];
    const Vertex *v = vertices_[tri.mesh].get();
    // Corner k of the oriented triangle is vertex slot[k] of the mesh triangle; the
    // orientation makes every edge function positive inside.
    int slot[3] = {0, 1, 2};
    const Vertex *p[3] = {&v[idx.x], &v[idx.y], &v[idx.z]};
    Int area = Int(p[1]->x - p[0]->x) * Int(p[2]->y - p[0]->y) -
               Int(p[1]->y - p[0]->y) * Int(p[2]->x - p[0]->x);
    if (area == 0) return;  // seen edge-on: no ray crosses it
    if (area < 0) {
        std::swap(p[1], p[2]);
        std::swap(slot[1], slot[2]);
        area = -area;
    }
    // The pixel centres of its bounding box in the region.
    int64_t x0, x1, y0, y1;
    CentreRange(std::min({p[0]->x, p[1]->x, p[2]->x}), std::max({p[0]->x, p[1]->x, p[2]->x}), &x0,
                &x1);
    CentreRange(std::min({p[0]->y, p[1]->y, p[2]->y}), std::max({p[0]->y, p[1]->y, p[2]->y}), &y0,
                &y1);
    x0 = std::max<int64_t>(x0, region.x0), x1 = std::min<int64_t>(x1, region.x1 - 1);
    y0 = std::max<int64_t>(y0, region.y0), y1 = std::min<int64_t>(y1, region.y1 - 1);
    if (x0 > x1 || y0 > y1) return;

    // Edge k runs from corner k + 1 to corner k + 2: E_k(P) = d × (P − start), which
    // is corner k's barycentric weight times 2·area. A centre on an edge (E_k = 0)
    // belongs to the triangle that holds it displaced by (ε, ε²): E_k(P + δ) has the
    // sign of −d.y, or of d.x when d.y = 0. Neighbours see a shared edge with opposite
    // d, so exactly one of them takes it; around a shared vertex, exactly one.
    Int dx[3], dy[3], rowStart[3];
    Int bias[3];  // 0 where E = 0 counts as inside, 1 where it does not
    const int64_t px0 = x0 * kOne + kHalf, py0 = y0 * kOne + kHalf;
    for (int k = 0; k < 3; ++k) {
        const Vertex &a = *p[(k + 1) % 3], &b = *p[(k + 2) % 3];
        dx[k] = Int(b.x - a.x), dy[k] = Int(b.y - a.y);
        rowStart[k] = dx[k] * Int(py0 - a.y) - dy[k] * Int(px0 - a.x);
        const bool onEdgeInside = dy[k] < 0 || (dy[k] == 0 && dx[k] > 0);
        bias[k] = onEdgeInside ? 0 : 1;
    }
    // The side the ray meets: area > 0 where the projected corners run like the image
    // axes, i.e. where cross(p1 − p0, p2 − p0) points along the view (as embree_scene's
    // facing test; only this raster's hits are merged with each other).
    const uint32_t geometry = tri.mesh | (slot[1] == 1 ? 0x80000000u : 0u);
    const double invArea = 1.0 / double(area);
    const double tCorner[3] = {p[0]->t, p[1]->t, p[2]->t};
    // The geometric normal, from the same float positions as a traced hit's: a mesh
    // without normals is shaded by it, one with normals where they cancel (rare, so
    // only then are the positions read).
    auto geometric = [&] {
        return glm::cross(mesh.positions[idx.y] - mesh.positions[idx.x],
                          mesh.positions[idx.z] - mesh.positions[idx.x]);
    };
    const glm::vec3 *shading = mesh.normals ? mesh.normals : mesh.positions;
    const glm::vec3 &s0 = shading[idx.x], &s1 = shading[idx.y], &s2 = shading[idx.z];
    // Without normals, every crossing of the triangle has its geometric normal: made once.
    const glm::vec3 flat = mesh.normals ? glm::vec3(0.0f) : geometric();
    const bool swapped = slot[1] != 1;
    const int w = tile.Width();
    for (int64_t y = y0; y <= y1; ++y) {
        Int e[3] = {rowStart[0], rowStart[1], rowStart[2]};
        const int64_t rowPixel = (y - tile.y0) * w - tile.x0;
        for (int64_t x = x0; x <= x1; ++x) {
            if (e[0] >= bias[0] && e[1] >= bias[1] && e[2] >= bias[2]) {
                const double l[3] = {double(e[0]) * invArea, double(e[1]) * invArea,
                                     double(e[2]) * invArea};
                const double t = l[0] * tCorner[0] + l[1] * tCorner[1] + l[2] * tCorner[2];
                if (t >= 0.0) {
                    // The mesh triangle's second and third vertex's weights.
                    const float u = float(swapped ? l[2] : l[1]), wv = float(swapped ? l[1] : l[2]);
                    glm::vec3 n;
                    if (!mesh.normals) {
                        n = flat;
                    } else {
                        n = InterpolatedNormal(s0, s1, s2, u, wv);
                        if (NormalCancels(n)) n = geometric();
                    }
                    out->Add(uint32_t(rowPixel + x),
                             MeshCrossing{float(t), geometry, tri.primitive, u, wv, n});
                }
            }
            for (int k = 0; k < 3; ++k) e[k] -= dy[k] * kOne;
        }
        for (int k = 0; k < 3; ++k) rowStart[k] += dx[k] * kOne;
    }
}

}  // namespace fluoray
