// EmbreeScene: the meshes of a view, traced with Embree 3 (the only Embree user).
//
// Set up once: one RTCDevice with an error callback, one static BVH over every visible
// mesh in world space (its MeshTransform applied), built with RTC_SCENE_FLAG_ROBUST so
// rays through shared edges and vertices never slip between triangles. Then per ray:
// every surface crossing along the ray, collected in ONE traversal by an intersection
// filter that records each candidate hit and rejects it (so Embree keeps looking), then
// sorted by t. No tnear stepping, hence no self-intersection epsilon and no fixed peel
// count: any number of transparent layers is exact. A ray through an edge shared by two
// triangles of one mesh is reported by both (watertight); such twins (same mesh, same
// side, |Δt| ≤ 1e-5·max(1, t)) are merged into one hit. Hits are shaded after the merge,
// the specular powers of a tile's (or a packet's) hits in one SIMD batch (pow_simd.h, bit
// for bit the scalar PowF, so a hit's colour does not depend on its batch).
//
// The pixel rays of an orthographic frame need no tracing: Rasterize gives the frame's
// PrimaryRaster (primary_raster.h), and TraceTile reads a tile's crossings from it when
// the SurfaceLayer carries one for its camera — the same hits (the same surfaces in the
// same order, t to float rounding), merged and shaded the same way, about 4× cheaper for
// the benchmark's million triangles (docs/meshes.md, "Cost").
//
// Shading (core/mesh.h): the two-sided headlight rgb = max(λ·Kd + Ks·λ^shininess, Ka),
// λ = |n·d| with n the interpolated vertex normal, then premultiplied by the mesh alpha.
//
// Tracing is const and thread-safe; the scene must outlive every trace.
#pragma once

#include <memory>
#include <vector>

#include "core/camera.h"
#include "core/image.h"
#include "core/mesh.h"
#include "core/ray.h"
#include "raymarch/primary_raster.h"
#include "raymarch/surface_hits.h"

namespace fluoray {

class EmbreeScene {
  public:
    // Builds the BVH of the visible meshes. Throws fluoray::Error when a mesh is
    // malformed (index out of range, non-finite transform) or Embree reports an error.
    explicit EmbreeScene(const std::vector<Mesh> &meshes);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene &) = delete;
    EmbreeScene &operator=(const EmbreeScene &) = delete;

    bool Empty() const;
    size_t TriangleCount() const;

    // Every hit with t in [ray.tMin, ray.tMax], sorted and shaded; depths for `camera`.
    // `occludeOnly` zeroes the colour and keeps the alpha (see SurfaceLayer).
    void Trace(const Ray &ray, const Camera &camera, bool occludeOnly, SurfaceHits *hits) const;
    // Up to 16 rays as one Embree packet (rtcIntersect16): hits[i] for rays[i].
    void Trace16(const Ray *rays, int count, const Camera &camera, bool occludeOnly,
                 SurfaceHits *hits) const;

    // The meshes rasterized for `camera`'s pixel rays (primary_raster.h), or null where
    // the raster does not apply (perspective, an empty scene): TraceTile then traces.
    std::unique_ptr<PrimaryRaster> Rasterize(const Camera &camera) const;
    // The hits of a tile's pixel rays from the raster: hits[(y − y0)·w + (x − x0)].
    void FinishTile(const PrimaryRaster &raster, const Camera &camera, ROI tile, bool occludeOnly,
                    std::vector<SurfaceHits> *hits) const;

    // The world-space mesh data, shared with the filter callback.
    struct Impl;

  private:
    std::unique_ptr<Impl> impl_;
};

// What a march composites besides the volumes. In a view whose channels are marched
// separately (layered or composite groups), the meshes are composited in colour into
// one march only and occlude in all the others (occludeOnly), so a mesh is seen once and
// still hides whatever lies behind it in every channel.
struct SurfaceLayer {
    const EmbreeScene *scene = nullptr;
    bool occludeOnly = false;
    // The meshes rasterized for this frame's camera (EmbreeScene::Rasterize), if the
    // frame made one: TraceTile then reads a tile's hits from it instead of tracing.
    const PrimaryRaster *raster = nullptr;
    bool Active() const { return scene && !scene->Empty(); }
};

// `layer` with a raster of its meshes for `camera`'s pixel rays: the layer's own when it
// matches the camera, else one made into *made (none where the raster does not apply,
// e.g. perspective: the marches then trace). Every march of a frame with meshes calls it,
// so a frame rasterizes once.
SurfaceLayer WithRaster(const SurfaceLayer &layer, const Camera &camera,
                        std::unique_ptr<PrimaryRaster> *made);

// Traces the pixel rays of a tile (camera.GenerateRay(x + ½, y + ½)), in packets of 16
// along each row, into hits[(y − tile.y0)·tile.Width() + (x − tile.x0)] (resized).
void TraceTile(const SurfaceLayer &layer, const Camera &camera, ROI tile,
               std::vector<SurfaceHits> *hits);

}  // namespace fluoray
