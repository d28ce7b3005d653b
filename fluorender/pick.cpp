#include "fluorender/pick.h"

#include <algorithm>
#include <cmath>

#include "core/math.h"

namespace fluoray {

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

}  // namespace fluoray
