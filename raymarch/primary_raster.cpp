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

// (kFractionBits and kBinBits: raster_build.h.)
constexpr int64_t kOne = int64_t(1) << kFractionBits;  // one pixel
constexpr int64_t kHalf = kOne / 2;                    // pixel centres at i·kOne + kHalf
constexpr int kBinSize = 1 << kBinBits;                // pixels, the tile size of a frame
// How many triangles ahead Crossings prefetches a bin's vertex indices and vertices.
constexpr uint32_t kPrefetchIndices = 16, kPrefetchVertices = 8;
// Within ±2^29 (8192 pixels) the edge functions fit int64; beyond, __int128 does; past
// 2^40 pixels the raster declines the view.
constexpr int64_t kInt64Range = int64_t(1) << 29;
constexpr double kMaxPixels = double(int64_t(1) << 40);

// Pixel indices whose centres lie in [lo, hi] (fixed point): [first, last]. (C++20's
// >> on a negative value is the floor division by 2^kFractionBits.)
FLUORAY_ALWAYS_INLINE inline int64_t FirstCentre(int64_t lo) {
    return (lo - kHalf + kOne - 1) >> kFractionBits;
}
FLUORAY_ALWAYS_INLINE inline void CentreRange(int64_t lo, int64_t hi, int64_t *first,
                                              int64_t *last) {
    *first = FirstCentre(lo);
    *last = (hi - kHalf) >> kFractionBits;
}

}  // namespace

PrimaryRaster::PrimaryRaster(const std::vector<RasterMesh> &meshes, const Camera &camera)
    : camera_(camera), meshes_(meshes) {
    // (16-bit mesh numbers in the bins' entries.)
    if (!Supports(camera) || camera.width <= 0 || camera.height <= 0 ||
        meshes.size() > UINT16_MAX) {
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

    // 2. Bin every triangle into the bins its covered pixel centres fall in (a small
    // triangle, raster_build.h) or its box's centres fall in (a larger one): counts (each
    // triangle's bins and coverage made in SIMD and kept on the way), then the triangles
    // by bin.
    binsX_ = (camera.width + kBinSize - 1) / kBinSize;
    binsY_ = (camera.height + kBinSize - 1) / kBinSize;
    // (16-bit bin coordinates: half the bytes to write and read again of 32-bit ones.)
    if (binsX_ > INT16_MAX || binsY_ > INT16_MAX) {
        valid_ = false;
        return;
    }
    struct BinRange {
        int16_t x0, x1, y0, y1;  // inclusive; x0 > x1: listed in no bin
    };
    // The ranges as TriangleCoverage packs them (raster_build.h: BinRange's bytes, x0 in
    // the low bits).
    static_assert(sizeof(BinRange) == sizeof(uint64_t) &&
                  std::endian::native == std::endian::little);
    auto unpack = [](uint64_t packed) FLUORAY_ALWAYS_INLINE {
        BinRange r;
        std::memcpy(&r, &packed, sizeof r);
        return r;
    };
    // (Every entry written.)
    std::vector<std::unique_ptr<uint64_t[]>> ranges(meshes_.size());
    std::vector<std::unique_ptr<uint16_t[]>> masks(meshes_.size());
    for (size_t m = 0; m < meshes_.size(); ++m) {
        ranges[m] = std::make_unique_for_overwrite<uint64_t[]>(meshes_[m].triangleCount);
        masks[m] = std::make_unique_for_overwrite<uint16_t[]>(meshes_[m].triangleCount);
    }
    // TriangleCoverage reads the triangles' indices and the vertices' x, y as arrays.
    static_assert(sizeof(glm::uvec3) == 3 * sizeof(uint32_t));
    const BinGrid grid{camera.width - 1, camera.height - 1};
    // Counts and fill in parallel over K slices of the triangles (in mesh order): slice
    // k's triangles of bin b go after those of slices < k, so every bin lists its
    // triangles in mesh order whatever the thread count. The count pass makes the bin
    // ranges and masks (makeRanges), the fill pass reads them.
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
            if (makeRanges && i0 + meshStart[m] < i1)
                TriangleCoverage(reinterpret_cast<const uint32_t *>(meshes_[m].triangles + i0),
                                 i1 - meshStart[m] - i0, reinterpret_cast<const int64_t *>(v), grid,
                                 &ranges[m][i0], &masks[m][i0]);
            for (size_t i = i0; i + meshStart[m] < i1; ++i) {
                const BinRange r = unpack(ranges[m][i]);
                const Triangle t{uint32_t(i), uint16_t(m), makeRanges ? uint16_t(0) : masks[m][i]};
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
                if (tri.mask)
                    RasterizeCovered(tri, region, tile, out);
                else if (small_)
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

namespace {

// A triangle's corners oriented so that every edge function is positive inside: corner k
// is vertex slot[k] of the mesh triangle, and twiceArea = cross(p1 − p0, p2 − p0) > 0.
template <typename Int, typename Vertex>
struct OrientedTriangle {
    const Vertex *p[3];
    int slot[3] = {0, 1, 2};
    Int twiceArea;
    // False where the triangle is seen edge-on: no ray crosses it.
    FLUORAY_ALWAYS_INLINE bool Orient(const Vertex *a, const Vertex *b, const Vertex *c) {
        p[0] = a, p[1] = b, p[2] = c;
        twiceArea = Int(p[1]->x - p[0]->x) * Int(p[2]->y - p[0]->y) -
                    Int(p[1]->y - p[0]->y) * Int(p[2]->x - p[0]->x);
        if (twiceArea == 0) return false;
        if (twiceArea < 0) {
            std::swap(p[1], p[2]);
            std::swap(slot[1], slot[2]);
            twiceArea = -twiceArea;
        }
        return true;
    }
    // E_k(P) for edge k, from corner k + 1 to corner k + 2: d × (P − start), corner k's
    // barycentric weight times twiceArea.
    FLUORAY_ALWAYS_INLINE Int Edge(int k, int64_t px, int64_t py) const {
        const Vertex &a = *p[(k + 1) % 3], &b = *p[(k + 2) % 3];
        return Int(b.x - a.x) * Int(py - a.y) - Int(b.y - a.y) * Int(px - a.x);
    }
};

// The crossings of one oriented triangle, from its edge functions at a covered centre.
struct CrossingMaker {
    const RasterMesh *mesh;
    glm::uvec3 idx;
    uint32_t geometry, primitive;
    bool swapped;  // slot[1] is the mesh triangle's third vertex
    double invArea;
    double tCorner[3];
    const glm::vec3 *s0, *s1, *s2;  // the vertex normals (a mesh without: unused)
    glm::vec3 flat;                 // without normals: the geometric normal of every crossing

    template <typename Int, typename Vertex>
    FLUORAY_ALWAYS_INLINE CrossingMaker(const RasterMesh &m, glm::uvec3 i, uint32_t meshIndex,
                                        uint32_t prim, const OrientedTriangle<Int, Vertex> &o)
        : mesh(&m), idx(i), primitive(prim) {
        // The side the ray meets: twiceArea > 0 where the projected corners run like the
        // image axes, i.e. where cross(p1 − p0, p2 − p0) points along the view (as
        // embree_scene's facing test; only this raster's hits are merged with each other).
        swapped = o.slot[1] != 1;
        geometry = meshIndex | (swapped ? 0u : 0x80000000u);
        invArea = 1.0 / double(o.twiceArea);
        for (int k = 0; k < 3; ++k) tCorner[k] = o.p[k]->t;
        const glm::vec3 *shading = m.normals ? m.normals : m.positions;
        s0 = &shading[idx.x], s1 = &shading[idx.y], s2 = &shading[idx.z];
        flat = m.normals ? glm::vec3(0.0f) : Geometric();
    }
    // The geometric normal, from the same float positions as a traced hit's: a mesh
    // without normals is shaded by it, one with normals where they cancel (rare, so only
    // then are the positions read).
    FLUORAY_ALWAYS_INLINE glm::vec3 Geometric() const {
        const glm::vec3 *p = mesh->positions;
        return glm::cross(p[idx.y] - p[idx.x], p[idx.z] - p[idx.x]);
    }
    // The crossing at a centre with edge functions e (inside), unless behind the ray's
    // origin.
    template <typename Int>
    FLUORAY_ALWAYS_INLINE void Add(const Int e[3], uint32_t pixel, TileCrossings *out) const {
        const double l[3] = {double(e[0]) * invArea, double(e[1]) * invArea,
                             double(e[2]) * invArea};
        const double t = l[0] * tCorner[0] + l[1] * tCorner[1] + l[2] * tCorner[2];
        if (!(t >= 0.0)) return;
        // The mesh triangle's second and third vertex's weights.
        const float u = float(swapped ? l[2] : l[1]), v = float(swapped ? l[1] : l[2]);
        glm::vec3 n;
        if (!mesh->normals) {
            n = flat;
        } else {
            n = InterpolatedNormal(*s0, *s1, *s2, u, v);
            if (NormalCancels(n)) n = Geometric();
        }
        out->Add(pixel, MeshCrossing{float(t), geometry, primitive, u, v, n});
    }
};

}  // namespace

void PrimaryRaster::RasterizeCovered(const Triangle &tri, ROI region, ROI tile,
                                     TileCrossings *out) const {
    const RasterMesh &mesh = meshes_[tri.mesh];
    const glm::uvec3 idx = mesh.triangles[tri.primitive];
    const Vertex *v = vertices_[tri.mesh].get();
    // A small box: every edge function is under 2^41 (raster_build.h), so int64 holds it
    // in any view. (Not edge-on: the build listed it.)
    OrientedTriangle<int64_t, Vertex> o;
    o.Orient(&v[idx.x], &v[idx.y], &v[idx.z]);
    const CrossingMaker maker(mesh, idx, tri.mesh, tri.primitive, o);
    // The window's first centre, as the build found it.
    const int64_t x0 = FirstCentre(std::min({v[idx.x].x, v[idx.y].x, v[idx.z].x}));
    const int64_t y0 = FirstCentre(std::min({v[idx.x].y, v[idx.y].y, v[idx.z].y}));
    const int w = tile.Width();
    for (uint32_t bits = tri.mask; bits != 0; bits &= bits - 1) {
        const int bit = std::countr_zero(bits);
        const int64_t x = x0 + bit % kMaskSize, y = y0 + bit / kMaskSize;
        // (A triangle listed in two bins has its covered centres of both.)
        if (x < region.x0 || x >= region.x1 || y < region.y0 || y >= region.y1) continue;
        const int64_t px = x * kOne + kHalf, py = y * kOne + kHalf;
        const int64_t e[3] = {o.Edge(0, px, py), o.Edge(1, px, py), o.Edge(2, px, py)};
        maker.Add(e, uint32_t((y - tile.y0) * w + (x - tile.x0)), out);
    }
}

template <typename Int>
void PrimaryRaster::RasterizeTriangle(const Triangle &tri, ROI region, ROI tile,
                                      TileCrossings *out) const {
    const RasterMesh &mesh = meshes_[tri.mesh];
    const glm::uvec3 idx = mesh.triangles[tri.primitive];
    const Vertex *v = vertices_[tri.mesh].get();
    OrientedTriangle<Int, Vertex> o;
    if (!o.Orient(&v[idx.x], &v[idx.y], &v[idx.z])) return;
    const Vertex *const *p = o.p;
    // The pixel centres of its bounding box in the region.
    int64_t x0, x1, y0, y1;
    CentreRange(std::min({p[0]->x, p[1]->x, p[2]->x}), std::max({p[0]->x, p[1]->x, p[2]->x}), &x0,
                &x1);
    CentreRange(std::min({p[0]->y, p[1]->y, p[2]->y}), std::max({p[0]->y, p[1]->y, p[2]->y}), &y0,
                &y1);
    x0 = std::max<int64_t>(x0, region.x0), x1 = std::min<int64_t>(x1, region.x1 - 1);
    y0 = std::max<int64_t>(y0, region.y0), y1 = std::min<int64_t>(y1, region.y1 - 1);
    if (x0 > x1 || y0 > y1) return;

    // Edge k runs from corner k + 1 to corner k + 2 (OrientedTriangle::Edge). A centre on
    // an edge (E_k = 0) belongs to the triangle that holds it displaced by (ε, ε²):
    // E_k(P + δ) has the sign of −d.y, or of d.x when d.y = 0. Neighbours see a shared
    // edge with opposite d, so exactly one of them takes it; around a shared vertex,
    // exactly one.
    Int dx[3], dy[3], rowStart[3];
    Int bias[3];  // 0 where E = 0 counts as inside, 1 where it does not
    const int64_t px0 = x0 * kOne + kHalf, py0 = y0 * kOne + kHalf;
    for (int k = 0; k < 3; ++k) {
        const Vertex &a = *p[(k + 1) % 3], &b = *p[(k + 2) % 3];
        dx[k] = Int(b.x - a.x), dy[k] = Int(b.y - a.y);
        rowStart[k] = o.Edge(k, px0, py0);
        const bool onEdgeInside = dy[k] < 0 || (dy[k] == 0 && dx[k] > 0);
        bias[k] = onEdgeInside ? 0 : 1;
    }
    const CrossingMaker maker(mesh, idx, tri.mesh, tri.primitive, o);
    const int w = tile.Width();
    for (int64_t y = y0; y <= y1; ++y) {
        Int e[3] = {rowStart[0], rowStart[1], rowStart[2]};
        const int64_t rowPixel = (y - tile.y0) * w - tile.x0;
        for (int64_t x = x0; x <= x1; ++x) {
            if (e[0] >= bias[0] && e[1] >= bias[1] && e[2] >= bias[2])
                maker.Add(e, uint32_t(rowPixel + x), out);
            for (int k = 0; k < 3; ++k) e[k] -= dy[k] * kOne;
        }
        for (int k = 0; k < 3; ++k) rowStart[k] += dx[k] * kOne;
    }
}

}  // namespace fluoray
