// The camera FluoRender 2.26 builds from a view's saved parameters (a .vrp project's
// [views/N/properties]), restated from VRenderGLView's projection and model-view set-up.
//
// Conventions, stated once (FluoRender's, in its words):
// - World space is physical, as in fluoray: a volume spans [0, n·spacing] per axis.
// - The model-view matrix is lookAt(eye, 0, up) · T(obj_trans) · Rx · Ry · Rz · T(−obj_center),
//   with Rx, Ry, Rz the object rotation obj_rot in degrees (default 0, 180, 180: x kept,
//   y and z flipped, so that the front view looks along +z with row 0 at y = 0).
// - The view rotation (rotation, degrees) is turned into a quaternion q by FluoRender's
//   Euler convention (heading about y, pitch about x, bank about z) times zero_quat; the
//   eye sits at q*·(0, 0, distance)·q and the up vector is q*·(0, 1, 0)·q.
// - distance = radius / tan(aov/2) / scale; radius is half the x-y diagonal of the
//   volumes' bounding box (FluoRender stores it in the project).
// - Orthographic: the window is ±radius·aspect/scale by ±radius/scale, with its near
//   plane one radius behind the eye (FluoRender's near = −far/100, far = 100·radius).
//   Perspective: vertical field of view aov, the eye at the distance above.
// - Free mode (free = 1) puts the eye 0.1 from `center` instead of orbiting the origin.
#pragma once

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/scene.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace fluoray {

struct FluoRenderView {
    bool perspective = false;                 // persp
    double aovDeg = 15.0;                     // aov (vertical field of view)
    bool free = false;                        // free
    glm::dvec3 center{0.0};                   // center (free mode only)
    glm::dvec3 rotationDeg{0.0};              // rotation
    glm::dvec4 zeroQuat{0.0, 0.0, 0.0, 1.0};  // zero_quat as x, y, z, w
    double radius = 348.0;                    // radius
    double scale = 1.0;                       // scale (m_scale_factor, whatever scale_mode)
    glm::dvec3 objCenter{0.0};                // obj_center
    glm::dvec3 objTrans{0.0};                 // obj_trans
    glm::dvec3 objRotDeg{0.0, 180.0, 180.0};  // obj_rot
    bool operator==(const FluoRenderView &) const = default;
};

// Rx·Ry·Rz of obj_rot (degrees): the object frame is M·(p − obj_center) + obj_trans.
glm::dmat3 FluoRenderObjectRotation(glm::dvec3 objRotDeg);

// FluoRender's pinned rotation centre (pin_rot_center = 1): it picks the voxel under the
// canvas centre and moves the object (obj_trans) so that voxel's centre sits on the view
// axis. Along the axis the move changes nothing in an orthographic picture; across it, it
// shifts the picture by up to half a voxel. Restated here without the data: the point of
// the centre ray nearest obj_center, snapped to the centre of its voxel in a grid of
// `spacing` whose first voxel starts at the origin. Returns the view with obj_trans set.
FluoRenderView PinRotationCentre(const FluoRenderView &view, glm::dvec3 spacing);

// FluoRender's eye in world space (the look-at eye, before the orthographic camera's
// step back): the origin of its eye-space z, which its fog measures.
glm::dvec3 FluoRenderEye(const FluoRenderView &view);

// The world point at the view's rotation centre: obj_center − Mᵀ·obj_trans.
glm::dvec3 FluoRenderOrigin(const FluoRenderView &view);

// The camera of `view` on a width × height canvas.
Camera FluoRenderCamera(const FluoRenderView &view, int width, int height);

// The same camera in SceneCamera's look-at form (it reproduces every ray exactly: the
// look-at form is any rigid placement plus an orthographic height or a field of view).
SceneCamera FluoRenderSceneCamera(const FluoRenderView &view);

}  // namespace fluoray
