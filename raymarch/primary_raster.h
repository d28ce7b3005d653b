// PrimaryRaster: every crossing of an orthographic camera's pixel rays with triangle
// meshes, found by rasterizing the triangles once per frame instead of tracing each
// pixel ray through a BVH (embree_scene.h uses it for the tiles of a frame).
//
// An orthographic pixel ray crosses a triangle exactly when its pixel centre lies inside
// the triangle projected onto the image plane, so the crossings of all pixel rays are
// the fragments of the triangles. Per frame: every vertex is projected once into fixed
// point (16 fraction bits of a pixel); every triangle whose box holds at most 4×4 pixel
// centres (a mesh finer than the image: most of a large one) has the centres it covers
// found in SIMD and is listed in the 16×16-pixel bins of those centres only, any other
// in the bins of its box's centres; per tile, the tile's bins are rasterized (a small
// triangle's crossings made at its covered centres, a larger one's centres tested one by
// one, by the same inside test). The edge functions are exact integers, and a pixel
// centre exactly on an edge or vertex belongs to the triangle for which that edge is a
// top or left edge (the GPU fill rule), so a ray through an edge or vertex shared by
// triangles of one surface meets that surface exactly once, and a ray between two
// triangles never slips through. The depth t is the triangle's plane at the pixel centre
// (barycentric interpolation of the vertex depths). Moving vertices to the fixed-point
// grid moves coverage by at most 2^-17 pixel.
//
// Perspective cameras, views in which a vertex projects farther than 2^40 pixels from
// the image, images over 2^19 pixels wide or high (16-bit bin coordinates) and more than
// 65,535 meshes (16-bit mesh numbers) are not supported (Supports / Valid): the caller
// traces instead.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/image.h"
#include "core/target_clones.h"

namespace fluoray {

// One crossing of a ray with a triangle, before shading (embree_scene.h shades it).
struct MeshCrossing {
    float t;
    uint32_t geometry;  // mesh index; top bit set where the ray meets the triangle's back
    uint32_t primitive;
    float u, v;  // barycentric weights of the triangle's second and third vertex
    // Traced crossings: the geometric normal, cross(p1 − p0, p2 − p0), not unit.
    // The raster's: the shading normal already, not unit (InterpolatedNormal below), made
    // while the triangle's vertices are at hand instead of read again per hit.
    glm::vec3 ng;
};

// The normal a crossing is shaded with, before normalization: the vertex normals n0, n1,
// n2 interpolated at the barycentric (u, v), or the geometric normal ng where they cancel.
// One expression for the raster and for traced hits, so both round alike.
inline glm::vec3 InterpolatedNormal(const glm::vec3 &n0, const glm::vec3 &n1, const glm::vec3 &n2,
                                    float u, float v) {
    return (1.0f - u - v) * n0 + u * n1 + v * n2;
}
inline bool NormalCancels(const glm::vec3 &n) {
    return !(glm::dot(n, n) > 1e-12f);
}

// A tile's crossings grouped by pixel (PrimaryRaster::Crossings): pixel i = (y − y0)·w +
// (x − x0) has Count(i) crossings from At(i), unsorted (the raster's order: the tile's
// bins in row order, each bin's triangles in mesh order). The raster writes each
// crossing straight into its pixel's slots, kSlots of them per pixel (a closed surface
// meets most rays twice); only a tile in which some pixel has more is grouped again
// into one flat buffer, each pixel's slots followed by its other crossings in raster
// order.
struct TileCrossings {
    static constexpr size_t kSlots = 4;
    std::vector<uint32_t> count;           // per pixel
    std::vector<MeshCrossing> slots;       // pixel i: its first kSlots from slots[i·kSlots]
    std::vector<MeshCrossing> overflow;    // the others, in raster order ...
    std::vector<uint32_t> overflowPixels;  // ... and the pixel of each
    // Where overflow is not empty: every pixel's crossings, grouped.
    bool grouped = false;
    std::vector<uint32_t> start;  // pixel i: crossings[start[i] .. start[i] + count[i])
    std::vector<MeshCrossing> crossings;
    std::vector<uint32_t> next;  // scratch of the regrouping: each pixel's next place
    size_t Count(size_t pixel) const { return count[pixel]; }
    MeshCrossing *At(size_t pixel) {
        return grouped ? crossings.data() + start[pixel] : slots.data() + pixel * kSlots;
    }
    // The raster's next crossing of pixel i.
    void Add(uint32_t pixel, const MeshCrossing &c) {
        uint32_t &n = count[pixel];
        if (n < kSlots) {
            slots[pixel * kSlots + n] = c;
        } else {
            overflow.push_back(c);
            overflowPixels.push_back(pixel);
        }
        ++n;
    }
};

// One mesh as the raster reads it: world-space positions, unit normals (null: the mesh
// is shaded by its geometric normal) and triangles (not owned).
struct RasterMesh {
    const glm::vec3 *positions = nullptr;
    const glm::vec3 *normals = nullptr;
    size_t vertexCount = 0;
    const glm::uvec3 *triangles = nullptr;
    size_t triangleCount = 0;
};

// std::llround(x) for |x| < 2^62 (the raster's fixed-point coordinates stay below 2^56),
// without the library call: x truncated, then one step away from zero where the dropped
// fraction (exact in double) is at least ½.
inline int64_t RoundHalfAway(double x) {
    const int64_t whole = int64_t(x);
    const double fraction = x - double(whole);
    return whole + int64_t(fraction >= 0.5) - int64_t(fraction <= -0.5);
}

class PrimaryRaster {
  public:
    static bool Supports(const Camera &camera) {
        return camera.projection == Projection::Orthographic;
    }
    // Projects and bins every triangle for `camera`'s pixel rays (camera.GenerateRay at
    // pixel centres, t in [0, ∞)). Runs in parallel. The meshes must outlive the raster.
    PrimaryRaster(const std::vector<RasterMesh> &meshes, const Camera &camera);

    // False when the view is out of the raster's range (see above).
    bool Valid() const { return valid_; }
    // True when `camera` has the same pixel rays as the raster's.
    bool Matches(const Camera &camera) const;

    // The crossings of the pixel rays of `tile`, grouped by pixel, each with its shading
    // normal (out is overwritten; its buffers are reused, so one TileCrossings per thread
    // allocates only at first).
    void Crossings(ROI tile, TileCrossings *out) const;

  private:
    struct Vertex {
        int64_t x, y;  // pixel position, 16 fraction bits; pixel centres at i + ½
        double t;      // depth along the ray
    };
    // A triangle listed in a bin, with its coverage where its box is small
    // (raster_build.h: bit 4j + i for the centre (x0 + i, y0 + j) of its box), else 0.
    struct Triangle {
        uint32_t primitive;
        uint16_t mesh;
        uint16_t mask;
    };
    // A triangle whose covered centres the build found: their crossings in the region.
    // (Always inline: into each clone of Crossings, core/target_clones.h.)
    FLUORAY_ALWAYS_INLINE inline void RasterizeCovered(const Triangle &tri, ROI region, ROI tile,
                                                       TileCrossings *out) const;
    // Any other: every centre of its box in the region tested.
    template <typename Int>
    FLUORAY_ALWAYS_INLINE inline void RasterizeTriangle(const Triangle &tri, ROI region, ROI tile,
                                                        TileCrossings *out) const;

    Camera camera_;
    bool valid_ = true;
    bool small_ = true;  // every vertex and pixel centre within ±2^29: int64 edge functions
    std::vector<RasterMesh> meshes_;
    std::vector<std::unique_ptr<Vertex[]>> vertices_;  // per mesh
    int binsX_ = 0, binsY_ = 0;
    std::vector<uint32_t> binStart_;  // triangles of bin b: binTriangles_[binStart_[b] ..]
    std::unique_ptr<Triangle[]> binTriangles_;
};

}  // namespace fluoray
