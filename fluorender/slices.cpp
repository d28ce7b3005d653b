#include "fluorender/slices.h"

#include <algorithm>
#include <cmath>

namespace fluoray {

namespace {

// The snapped view direction (compute_snapview with snap 0.4), unit; false when the
// input is degenerate.
bool SnappedView(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir, glm::dvec3 *out) {
    glm::dvec3 n(size);
    if (!(glm::length(viewDir) > 0.0) || n.x < 1.0 || n.y < 1.0 || n.z < 1.0 ||
        !(spacing.x > 0.0 && spacing.y > 0.0 && spacing.z > 0.0))
        return false;
    glm::dvec3 w = glm::normalize(viewDir);
    for (int i = 0; i < 3; ++i) {
        double a = std::fabs(w[i]);
        w[i] = a < 0.3 ? 0.0 : a < 0.4 ? w[i] * 4.0 * (a - 0.3) / a : w[i];
    }
    if (!(glm::length(w) > 0.0)) return false;
    *out = glm::normalize(w);
    return true;
}

// The rate scale R(v) of compute_rate_scale for the texture-space slice normal v.
double RateScale(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 v) {
    glm::dvec3 n(size);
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
    return rateScale;
}

}  // namespace

double FluoRenderSliceDensity(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir) {
    glm::dvec3 w;
    if (!SnappedView(size, spacing, viewDir, &w)) return 1.0;
    glm::dvec3 n(size), d = glm::normalize(viewDir);
    // The slice normal in the texture's unit cube.
    glm::dvec3 extent = n * spacing;
    glm::dvec3 v = glm::normalize(w * extent);
    // Slices per unit of fluoray's index-space step (r cancels).
    double cellDiagonal = glm::length(1.0 / n);  // texture units
    double slicesPerWorld =
        std::fabs(glm::dot(v, d / extent)) * RateScale(size, spacing, v) / cellDiagonal;
    double stepsPerWorld = glm::length(d / spacing);  // fluoray's, at r = 1
    return slicesPerWorld > 0.0 ? slicesPerWorld / stepsPerWorld : 1.0;
}

FluoRenderSlicePlanes FluoRenderSlices(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir) {
    FluoRenderSlicePlanes p;
    glm::dvec3 w;
    if (!SnappedView(size, spacing, viewDir, &w)) return p;
    glm::dvec3 n(size), extent = n * spacing;
    glm::dvec3 v = glm::normalize(w * extent);
    // A texture-space plane dot(q, v) = s is the world plane dot(x, w) = |w·extent|·s.
    const double scale = glm::length(w * extent);
    p.normal = w;
    for (int c = 0; c < 8; ++c) {
        glm::dvec3 corner((c & 1) ? extent.x : 0.0, (c & 2) ? extent.y : 0.0,
                          (c & 4) ? extent.z : 0.0);
        if (c == 0 || glm::dot(corner, w) > p.far) p.far = glm::dot(corner, w);
    }
    p.spacing = scale * glm::length(1.0 / n) / RateScale(size, spacing, v);
    return p;
}

}  // namespace fluoray
