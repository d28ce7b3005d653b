// Surface hits along one ray: where the ray crosses a mesh, already shaded, in order of
// distance. The integrator (integrator.h) composites each hit into the ray integral at
// its exact depth; embree_scene.h fills the list.
//
// Conventions, stated once:
// - t is the ray parameter (the same t as the integrator's samples, world units along a
//   unit direction); depth is the eye-space depth of the hit point (core/image.h).
// - rgba is premultiplied: (rgb·α, α), rgb from the mesh headlight (core/mesh.h).
// - Hits are sorted by t (ties keep Embree's order of geometry, then triangle).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace fluoray {

struct SurfaceHit {
    float t = 0.0f;
    float depth = 0.0f;
    glm::vec3 normal{0.0f, 0.0f, 1.0f};  // unit, world space, turned towards the eye
    glm::vec4 rgba{0.0f};
    uint32_t geometry = 0;  // which mesh (for merging the duplicate hits of a shared edge)
};

struct SurfaceHits {
    std::vector<SurfaceHit> hits;
    void Clear() { hits.clear(); }
    bool Empty() const { return hits.empty(); }
};

// Front-to-back "over" of one premultiplied hit onto the accumulated colour.
inline void CompositeOver(glm::vec4 c, glm::vec4 *acc) {
    float transmit = 1.0f - acc->a;
    acc->r += transmit * c.r;
    acc->g += transmit * c.g;
    acc->b += transmit * c.b;
    acc->a += transmit * c.a;
}

}  // namespace fluoray
