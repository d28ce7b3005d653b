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

namespace {

// VolumeData::GetTransferedValue without the gradient: A·t(v) at one voxel.
double TransferredValue(const Volume &vol, const TransferFunction &tf, int x, int y, int z) {
    // In double, as FluoRender: a u8 255 is exactly 1 and passes hi = 1.
    double raw = vol.Value(x, y, z), v = raw / 255.0;
    if (vol.type == VoxelType::U16) v = raw / double(MaxValue(vol));
    if (vol.type == VoxelType::F32) {
        double w = double(vol.rangeMax) - double(vol.rangeMin);
        v = w > 0.0 ? (raw - double(vol.rangeMin)) / w : raw;
    }
    if (tf.invert) v = 1.0 - v;
    double lo = tf.low, hi = tf.high, w = tf.softness;
    if (v < lo - w || v > hi + w) return 0.0;
    if (v < lo)
        v *= (w - lo + v) / w;
    else if (v > hi)
        v *= (w - v + hi) / w;
    double e = 1.0 / tf.gamma3d;
    double t =
        std::pow(Clamp(v / tf.offset, e < 1.0 ? (1.0 - e) * 1e-5 : 0.0, e > 1.0 ? 0.9999 : 1.0), e);
    return t * tf.alpha;
}

}  // namespace

bool FluoRenderPick(const Volume &vol, const TransferFunction &tf, bool mip, const Box &clip,
                    const Camera &camera, double threshold, glm::dvec3 *point) {
    glm::dvec3 spacing = vol.spacing;
    glm::dvec3 size = glm::dvec3(vol.size) * spacing;
    glm::dvec3 o = camera.position, d = camera.forward;
    glm::dvec3 clipLo = glm::dvec3(glm::min(clip.lo, clip.hi)) * size;
    glm::dvec3 clipHi = glm::dvec3(glm::max(clip.lo, clip.hi)) * size;
    // Entry of the centre line into a box, whatever the sign of t.
    auto entry = [&](glm::dvec3 lo, glm::dvec3 hi, double *t) {
        double tn = -1e300, tf = 1e300;
        for (int a = 0; a < 3; ++a) {
            if (d[a] == 0.0) {
                if (o[a] < lo[a] || o[a] > hi[a]) return false;
                continue;
            }
            double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
            tn = std::max(tn, std::min(ta, tb));
            tf = std::min(tf, std::max(ta, tb));
        }
        *t = tn;
        return tn <= tf;
    };
    double tClip;
    if (!entry(clipLo, clipHi, &tClip)) return false;
    double t0;
    if (entry(glm::dvec3(0.0), size, &t0)) {
        double rate = tf.sampleRate > 0.0f ? tf.sampleRate : 1.0;
        double step = glm::length(spacing) / rate;
        glm::dvec3 hit = o + t0 * d;
        glm::ivec3 picked(-1);
        double acc = 0.0;
        bool found = false;
        // Ends one voxel past the far face, as FluoRender's loop does (n is in bounds).
        for (int i = 0; i < (1 << 24); ++i, hit += d * step) {
            glm::ivec3 ix(int(hit.x / spacing.x), int(hit.y / spacing.y), int(hit.z / spacing.z));
            if (ix.x < 0 || ix.y < 0 || ix.z < 0 || ix.x > vol.size.x || ix.y > vol.size.y ||
                ix.z > vol.size.z)
                break;
            glm::dvec3 f = hit / size;
            if (glm::any(glm::lessThan(f, clipLo / size)) ||
                glm::any(glm::greaterThan(f, clipHi / size)))
                continue;
            ix = glm::min(ix, vol.size - 1);
            double u = TransferredValue(vol, tf, ix.x, ix.y, ix.z);
            if (mip) {
                if (u > acc) acc = u, picked = ix, found = true;
                continue;
            }
            if (u > 0.0) {
                double a = 1.0 - std::pow(Clamp(1.0 - u, 0.0, 1.0), rate);
                acc += a * (1.0 - acc);
                picked = ix;
            }
            if (acc > threshold || acc >= 1.0) {
                found = picked.x >= 0;
                break;
            }
        }
        if (found) {
            *point = (glm::dvec3(picked) + 0.5) * spacing;
            return true;
        }
    }
    *point = o + tClip * d;
    return true;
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

double FluoRenderSliceDensity(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir) {
    glm::dvec3 n(size);
    if (!(glm::length(viewDir) > 0.0) || n.x < 1.0 || n.y < 1.0 || n.z < 1.0 ||
        !(spacing.x > 0.0 && spacing.y > 0.0 && spacing.z > 0.0))
        return 1.0;
    glm::dvec3 d = glm::normalize(viewDir);
    // 1. The snapped view direction (compute_snapview with snap 0.4).
    glm::dvec3 w = d;
    for (int i = 0; i < 3; ++i) {
        double a = std::fabs(w[i]);
        w[i] = a < 0.3 ? 0.0 : a < 0.4 ? w[i] * 4.0 * (a - 0.3) / a : w[i];
    }
    if (!(glm::length(w) > 0.0)) return 1.0;
    // 2. The slice normal in the texture's unit cube.
    glm::dvec3 extent = n * spacing;
    glm::dvec3 v = glm::normalize(glm::normalize(w) * extent);
    // 3. The rate scale R(v).
    double zFactor = spacing.z / std::max(spacing.x, spacing.y);
    glm::dvec3 k(n.x / n.z, n.y / n.z, zFactor > 1.0 && zFactor < 100.0 ? std::sqrt(zFactor) : 1.0);
    int axes[3], count = 0;
    for (int i = 0; i < 3; ++i)
        if (std::fabs(v[i]) >= 1e-4) axes[count++] = i;
    double rateScale = 1.0;
    if (count == 1) {
        rateScale = k[axes[0]];
    } else if (count == 2) {
        int i = axes[0], j = axes[1];
        double ai = 1.0 / v[i], aj = 1.0 / v[j];
        rateScale = k[i] * k[j] * std::sqrt(ai * ai + aj * aj) /
                    std::sqrt(k[i] * k[i] * ai * ai + k[j] * k[j] * aj * aj);
    } else if (count == 3) {
        glm::dvec3 a = 1.0 / v, ka = k * a;
        rateScale =
            k.x * k.y * k.z *
            std::sqrt(a.x * a.x * a.y * a.y + a.y * a.y * a.z * a.z + a.z * a.z * a.x * a.x) /
            std::sqrt(ka.x * ka.x * ka.y * ka.y + ka.x * ka.x * ka.z * ka.z +
                      ka.y * ka.y * ka.z * ka.z);
    }
    // 4. Slices per unit of fluoray's index-space step (r cancels).
    double cellDiagonal = glm::length(1.0 / n);  // texture units
    double slicesPerWorld = std::fabs(glm::dot(v, d / extent)) * rateScale / cellDiagonal;
    double stepsPerWorld = glm::length(d / spacing);  // fluoray's, at r = 1
    return slicesPerWorld > 0.0 ? slicesPerWorld / stepsPerWorld : 1.0;
}

}  // namespace fluoray
