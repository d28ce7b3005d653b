#include "raymarch/integrator.h"

#include <cmath>

#include "core/pow.h"
#include "raymarch/ray_setup.h"
#include "raymarch/sample_march.h"
#include "raymarch/surface_hits.h"

namespace fluoray {

float HeadlightShading(float lambda, float a, float ns) {
    // λ^ns as a GPU's pow computes it (exp2(ns·log2 λ), core/pow.h), so the SIMD marcher
    // can evaluate it lane for lane to the same bit.
    float p = 0.3f + 0.7f * lambda + PowF(lambda, ns);  // ks = 1
    return a < 1.0f ? a * p + 1.0f - a : (a - 1.0f) * lambda + (2.0f - a) * p;
}

MarchContext CommitMarch(const Volume &volume, const TransferFunction &tfIn,
                         const MarchSettings &settings, const Camera &camera) {
    MarchContext ctx;
    ctx.volume = &volume;
    ctx.settings = settings;
    ctx.camera = camera;
    float rate = tfIn.sampleRate > 0.0f ? tfIn.sampleRate : 1.0f;
    const float stepScale = settings.stepScale > 0.0f ? settings.stepScale : 1.0f;
    ctx.stepIndex = 1.0f / (rate * stepScale);
    if (settings.sliceSpacing > 0.0f) ctx.sliceStep = settings.sliceSpacing / rate;

    TransferFunction tf = tfIn;
    // DVR opacity correction, k = Δ/Δ0.
    float k = 1.0f / rate;
    if (settings.mode != RenderMode::Dvr) {
        // Plain MIP ([C], spec section 3): A = 1, thresholds 0/1, boundary 0, colour
        // value 1, no opacity correction. Colour-mapped MIP renders a white MIP with
        // γ = 1 and offset 1; the 2D pass colours it.
        tf.alpha = 1.0f;
        tf.low = 0.0f;
        tf.high = 1.0f;
        tf.softness = 0.0f;
        tf.boundary = 0.0f;
        tf.luminance = 1.0f;
        tf.shading = false;
        tf.alphaEnabled = true;
        k = 1.0f;
        if (settings.mode == RenderMode::Cmip) {
            tf.color = glm::vec3(1.0f);
            tf.gamma3d = 1.0f;
            tf.offset = 1.0f;
        }
    }
    ctx.tf = CommitTransferFunction(tf, volume, k);
    ctx.shading = tf.shading && settings.mode == RenderMode::Dvr;
    ctx.shadingSpecular = tf.highShading;
    ctx.shadingAmbient = 2.0f - tf.lowShading;
    ctx.needGradient =
        tf.boundary > 0.0f || ctx.shading ||
        (settings.mode == RenderMode::Cmip && settings.colormapSource == ColormapSource::Gradient);
    ctx.gradientScale = 0.5f * std::fabs(ctx.tf.s) * ctx.tf.normScale;

    ctx.spacing = glm::vec3(volume.spacing);
    ctx.invSpacing = 1.0f / ctx.spacing;
    ctx.gridSize = glm::vec3(volume.size);
    Box world = volume.WorldBounds();
    glm::vec3 lo = glm::clamp(glm::min(settings.clip.lo, settings.clip.hi), 0.0f, 1.0f);
    glm::vec3 hi = glm::clamp(glm::max(settings.clip.lo, settings.clip.hi), 0.0f, 1.0f);
    ctx.worldClip.lo = world.lo + lo * world.Size();
    ctx.worldClip.hi = world.lo + hi * world.Size();

    // Near and far eye depths of the clip box: the fog range and the depth units of the
    // shadow pass.
    float dn = kInfinity, df = -kInfinity;
    for (int c = 0; c < 8; ++c) {
        glm::vec3 p((c & 1) ? ctx.worldClip.hi.x : ctx.worldClip.lo.x,
                    (c & 2) ? ctx.worldClip.hi.y : ctx.worldClip.lo.y,
                    (c & 4) ? ctx.worldClip.hi.z : ctx.worldClip.lo.z);
        float d = camera.Depth(p);
        dn = std::min(dn, d), df = std::max(df, d);
    }
    ctx.depthNear = camera.projection == Projection::Perspective ? std::max(dn, 1e-3f) : dn;
    ctx.depthFar = std::max(df, ctx.depthNear + 1e-6f);
    ctx.fogStart = ctx.depthNear, ctx.fogEnd = ctx.depthFar;
    if (settings.fogEnd > settings.fogStart) {
        ctx.fogFold = true;
        ctx.fogEye = settings.fogEye;
        ctx.fogStart = settings.fogStart, ctx.fogEnd = settings.fogEnd;
    }
    if (settings.fluorenderGradient)
        ctx.gradientStepZ = std::min(1.0f, float(volume.size.z) / float(volume.size.x));
    return ctx;
}

float Fog(const MarchContext &ctx, float depth) {
    if (ctx.fogFold) depth = std::fabs(depth - ctx.fogEye);
    float z = Saturate((depth - ctx.fogStart) / (ctx.fogEnd - ctx.fogStart));
    // e^x as a GPU's exp (core/pow.h ExpF), so the SIMD marcher matches it to the bit.
    float f = 1.0f - ExpF(-(2.5f * z) * (2.5f * z));
    return f * ctx.settings.fog;
}

namespace {

// The whole ray as one range of the shared step (sample_march.h).
template <typename T>
PixelResult IntegrateTyped(const Ray &ray, const MarchContext &ctx, const SurfaceHits *hits) {
    RaySetup r = SetupRay(ray, ctx);
    if (!r.hit) return MissedRay(ctx, hits);
    const VoxelGrid<T> grid(*ctx.volume);
    RayState s;
    if (ctx.settings.mode == RenderMode::Dvr) {
        MarchDvr(ray, ctx, r, grid, hits, 0, r.samples, &s);
        return FinishDvr(ctx, hits, s);
    }
    MarchMip(ctx, r, grid, hits, 0, r.samples, &s);
    return FinishMip(ctx, r, hits, s);
}

}  // namespace

bool CompositeSurfaceHits(const SurfaceHits *hits, size_t *next, float tLimit,
                          const MarchContext &ctx, glm::vec4 *acc, PixelResult *out, float *depth,
                          bool *depthSet) {
    if (!hits) return false;
    const std::vector<SurfaceHit> &h = hits->hits;
    while (*next < h.size() && h[*next].t < tLimit) {
        const SurfaceHit &s = h[(*next)++];
        glm::vec4 c = s.rgba;
        if (ctx.settings.fog > 0.0f) {
            float f = Fog(ctx, s.depth);
            c.r *= 1.0f - f, c.g *= 1.0f - f, c.b *= 1.0f - f;
        }
        if (ctx.settings.surfaceDepth && out->surfaceDepth == kInfinity && c.a >= kSurfaceAlpha)
            out->surfaceDepth = s.depth;
        CompositeOver(c, acc);
        if (!*depthSet && acc->a > 0.5f) *depth = s.depth, *depthSet = true;
        if (acc->a >= ctx.settings.earlyTermination) return true;
    }
    return false;
}

PixelResult IntegrateRay(const Ray &ray, const MarchContext &ctx, const SurfaceHits *hits) {
    switch (ctx.volume->type) {
        case VoxelType::U8:
            return IntegrateTyped<uint8_t>(ray, ctx, hits);
        case VoxelType::U16:
            return IntegrateTyped<uint16_t>(ray, ctx, hits);
        case VoxelType::F32:
            return IntegrateTyped<float>(ray, ctx, hits);
    }
    return PixelResult{};
}

}  // namespace fluoray
