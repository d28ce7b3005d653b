#include "core/fluorender_camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "core/math.h"

namespace fluoray {

namespace {

// FluoRender's Euler angles to a quaternion: heading h about y (ry), pitch p about x
// (rx), bank b about z (rz), composed as q = q_h · q_p · q_b.
glm::dquat EulerQuat(glm::dvec3 deg) {
    glm::dquat qh = glm::angleAxis(Radians(deg.y), glm::dvec3(0, 1, 0));
    glm::dquat qp = glm::angleAxis(Radians(deg.x), glm::dvec3(1, 0, 0));
    glm::dquat qb = glm::angleAxis(Radians(deg.z), glm::dvec3(0, 0, 1));
    return qh * qp * qb;
}

// Rotation matrix of a right-multiplied glm::rotate about a unit axis.
glm::dmat3 AxisRotation(double deg, glm::dvec3 axis) {
    return glm::mat3_cast(glm::angleAxis(Radians(deg), axis));
}

}  // namespace

glm::dmat3 FluoRenderObjectRotation(glm::dvec3 r) {
    return AxisRotation(r.x, {1, 0, 0}) * AxisRotation(r.y, {0, 1, 0}) *
           AxisRotation(r.z, {0, 0, 1});
}

FluoRenderView PinRotationCentre(const FluoRenderView &view, glm::dvec3 spacing) {
    FluoRenderView v = view;
    if (v.free || !(spacing.x > 0.0 && spacing.y > 0.0 && spacing.z > 0.0)) return v;
    // The view axis: the camera's position lies on it, along forward.
    Camera cam = FluoRenderCamera(v, 2, 2);
    glm::dvec3 o = cam.position, f = cam.forward;
    glm::dvec3 p0 = o + f * glm::dot(v.objCenter - o, f);
    glm::dvec3 p = (glm::floor(p0 / spacing) + 0.5) * spacing;
    v.objTrans = -(FluoRenderObjectRotation(v.objRotDeg) * (p - v.objCenter));
    return v;
}

Camera FluoRenderCamera(const FluoRenderView &v, int width, int height) {
    // 1. The view: eye and up from the rotation quaternion. q*·x·q rotates x by q⁻¹.
    glm::dquat zq(v.zeroQuat.w, v.zeroQuat.x, v.zeroQuat.y, v.zeroQuat.z);
    glm::dquat q = EulerQuat(v.rotationDeg) * zq;
    glm::dmat3 inverseRot = glm::mat3_cast(glm::conjugate(glm::normalize(q)));
    double scale = v.scale > 0.0 ? v.scale : 1.0;
    double tanHalf = std::tan(Radians(v.aovDeg) * 0.5);
    double distance = v.radius / tanHalf / scale;
    glm::dvec3 eyeDir = inverseRot * glm::dvec3(0, 0, 1);
    glm::dvec3 up = inverseRot * glm::dvec3(0, 1, 0);
    glm::dvec3 target = v.free ? v.center : glm::dvec3(0.0);
    glm::dvec3 eye = target + eyeDir * (v.free ? 0.1 : distance);

    // 2. lookAt's basis in the object frame: f towards the target, s to the right,
    //    u' up in the picture.
    glm::dvec3 f = glm::normalize(target - eye);
    glm::dvec3 s = glm::normalize(glm::cross(f, up));
    glm::dvec3 u = glm::cross(s, f);

    // 3. Back to world space through the object transform p ↦ M(p − c) + t, where
    //    M = Rx·Ry·Rz is orthonormal, so its inverse is its transpose.
    glm::dmat3 m = FluoRenderObjectRotation(v.objRotDeg);
    glm::dmat3 mt = glm::transpose(m);
    Camera cam;
    cam.width = width;
    cam.height = height;
    cam.forward = glm::normalize(mt * f);
    cam.right = glm::normalize(mt * s);
    cam.down = glm::normalize(-(mt * u));
    glm::dvec3 eyeWorld = v.objCenter + mt * (eye - v.objTrans);

    if (v.perspective) {
        cam.projection = Projection::Perspective;
        cam.halfHeight = tanHalf;
        cam.position = eyeWorld;
    } else {
        cam.projection = Projection::Orthographic;
        cam.halfHeight = v.radius / scale;
        // The near plane sits one radius behind the eye (glm::ortho near = −far/100).
        cam.position = eyeWorld - cam.forward * v.radius;
    }
    return cam;
}

glm::dvec3 FluoRenderEye(const FluoRenderView &v) {
    Camera cam = FluoRenderCamera(v, 1, 1);
    return v.perspective ? cam.position : cam.position + cam.forward * v.radius;
}

glm::dvec3 FluoRenderOrigin(const FluoRenderView &v) {
    return v.objCenter - glm::transpose(FluoRenderObjectRotation(v.objRotDeg)) * v.objTrans;
}

SceneCamera FluoRenderSceneCamera(const FluoRenderView &view) {
    Camera cam = FluoRenderCamera(view, 1, 1);
    SceneCamera sc;
    sc.lookAt = true;
    sc.eye = cam.position;
    sc.target = cam.position + cam.forward;
    sc.up = -cam.down;
    sc.settings.projection = cam.projection;
    if (cam.projection == Projection::Orthographic) {
        sc.orthoHeight = 2.0 * cam.halfHeight;
    } else {
        sc.settings.fovYDeg = view.aovDeg;
    }
    return sc;
}

}  // namespace fluoray
