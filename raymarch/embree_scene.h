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
// side, |Δt| ≤ 1e-5·max(1, t)) are merged into one hit.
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
    bool Active() const { return scene && !scene->Empty(); }
};

// Traces the pixel rays of a tile (camera.GenerateRay(x + ½, y + ½)), in packets of 16
// along each row, into hits[(y − tile.y0)·tile.Width() + (x − tile.x0)] (resized).
void TraceTile(const SurfaceLayer &layer, const Camera &camera, ROI tile,
               std::vector<SurfaceHits> *hits);

}  // namespace fluoray
