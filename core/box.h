// Axis-aligned box and ray-box intersection (slab method).
#pragma once

#include <glm/glm.hpp>

#include "core/ray.h"

namespace fluoray {

struct Box {
    glm::vec3 lo{0.0f};
    glm::vec3 hi{0.0f};

    glm::vec3 Size() const { return hi - lo; }
    glm::vec3 Centre() const { return 0.5f * (lo + hi); }
    bool Empty() const { return !(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z); }
    bool operator==(const Box &) const = default;
};

// Parametric interval [t0, t1] of the ray inside the box, clipped to [ray.tMin, ray.tMax].
// Returns false when the ray misses. Division by a zero direction component yields
// ±infinity, which the min/max below handle (IEEE semantics, no branches).
inline bool IntersectBox(const Ray &ray, const Box &box, float *t0, float *t1) {
    glm::vec3 inv = 1.0f / ray.d;
    glm::vec3 ta = (box.lo - ray.o) * inv;
    glm::vec3 tb = (box.hi - ray.o) * inv;
    glm::vec3 tNear = glm::min(ta, tb);
    glm::vec3 tFar = glm::max(ta, tb);
    // A zero direction component with the origin exactly on a face gives 0·inf = NaN;
    // treat NaN as "no constraint" on that axis.
    float n = ray.tMin, f = ray.tMax;
    for (int a = 0; a < 3; ++a) {
        if (tNear[a] == tNear[a]) n = std::max(n, tNear[a]);
        if (tFar[a] == tFar[a]) f = std::min(f, tFar[a]);
    }
    *t0 = n;
    *t1 = f;
    return n < f;
}

}  // namespace fluoray
