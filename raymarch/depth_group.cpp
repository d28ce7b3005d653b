#include "raymarch/depth_group.h"

#include <cmath>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/parallel.h"
#include "raymarch/packet_march.h"
#include "raymarch/render.h"

namespace fluoray {

std::vector<MarchContext> CommitDepthGroup(const std::vector<DepthGroupChannel> &channels,
                                           const Camera &camera) {
    if (channels.empty()) throw Error("depth group: no channels");
    const Volume &v0 = *channels[0].volume;
    float rate = 0.0f;
    for (size_t i = 0; i < channels.size(); ++i) {
        const DepthGroupChannel &c = channels[i];
        if (c.volume->size != v0.size || c.volume->spacing != v0.spacing)
            throw Error("depth group: channel " + std::to_string(i) + " is on a different grid (" +
                        std::to_string(c.volume->size.x) + "x" + std::to_string(c.volume->size.y) +
                        "x" + std::to_string(c.volume->size.z) + ") than channel 0 (" +
                        std::to_string(v0.size.x) + "x" + std::to_string(v0.size.y) + "x" +
                        std::to_string(v0.size.z) + "); depth mode needs a shared grid");
        if (c.settings.mode != channels[0].settings.mode)
            throw Error("depth group: all channels need the same mode (channel " +
                        std::to_string(i) + " is " + RenderModeName(c.settings.mode) +
                        ", channel 0 " + RenderModeName(channels[0].settings.mode) + ")");
        if (c.settings.mode == RenderMode::Cmip)
            throw Error(
                "depth group: colour-mapped MIP is a per-channel mode; use a layered or "
                "composite group");
        rate = std::max(rate, c.tf.sampleRate);
    }
    std::vector<MarchContext> ctx;
    for (const DepthGroupChannel &c : channels) {
        TransferFunction tf = c.tf;
        tf.sampleRate = rate;
        MarchSettings s = c.settings;
        s.interpolation = channels[0].settings.interpolation;
        s.clip = channels[0].settings.clip;
        ctx.push_back(CommitMarch(*c.volume, tf, s, camera));
    }
    return ctx;
}

namespace {

struct GroupSample {
    bool contributes = false;
    glm::vec4 color{0.0f};
    float t = 0.0f;
};

// One channel's sample at index-space position p: the same steps as the single-channel
// integrator (integrator.cpp), for a sample it has already placed.
template <typename T>
GroupSample EvaluateSample(const MarchContext &ctx, glm::vec3 p, glm::vec3 dir) {
    const VoxelGrid<T> grid(*ctx.volume);
    const TransferFunctionConstants &tf = ctx.tf;
    GroupSample out;
    float x = Sample(grid, p, ctx.settings.interpolation) * tf.normScale + tf.normBias;
    glm::vec3 delta(0.0f);
    float g = 0.0f;
    if (ctx.needGradient) {
        delta = CentralDifference(grid, p, ctx.settings.interpolation, ctx.gradientStepZ);
        g = ctx.gradientScale * glm::length(delta);
    }
    float v, t;
    if (!EvaluateIntensity(tf, x, g, &v, &t)) {
        if (tf.solid && ctx.settings.mode == RenderMode::Dvr) {
            out.contributes = true;
            out.color = glm::vec4(0, 0, 0, 1);
        }
        return out;
    }
    out.contributes = true;
    out.t = t;
    out.color = SampleColor(tf, t);
    if (ctx.shading) {
        glm::vec3 n = delta * ctx.spacing;
        float len = glm::length(n);
        if (len > 0.0f) {
            float s = HeadlightShading(std::fabs(glm::dot(dir, n / len)), ctx.shadingAmbient,
                                       ctx.shadingSpecular);
            out.color.r *= s, out.color.g *= s, out.color.b *= s;
        }
    }
    return out;
}

GroupSample EvaluateSampleAny(const MarchContext &ctx, glm::vec3 p, glm::vec3 dir) {
    switch (ctx.volume->type) {
        case VoxelType::U8:
            return EvaluateSample<uint8_t>(ctx, p, dir);
        case VoxelType::U16:
            return EvaluateSample<uint16_t>(ctx, p, dir);
        case VoxelType::F32:
            return EvaluateSample<float>(ctx, p, dir);
    }
    return {};
}

}  // namespace

PixelResult IntegrateRayDepthGroup(const Ray &ray, const std::vector<MarchContext> &contexts,
                                   const SurfaceHits *hits) {
    const MarchContext &c0 = contexts[0];
    PixelResult out;
    float t0, t1;
    if (!IntersectBox(ray, c0.worldClip, &t0, &t1)) {
        // Mesh surfaces outside the volume box still show.
        glm::vec4 acc(0.0f);
        size_t next = 0;
        bool depthSet = false;
        CompositeSurfaceHits(hits, &next, kInfinity, c0, &acc, &out, &out.depth, &depthSet);
        out.rgba = acc;
        return out;
    }
    glm::vec3 oIndex = ray.o * c0.invSpacing - 0.5f;
    glm::vec3 dIndex = ray.d * c0.invSpacing;
    float len = glm::length(dIndex);
    if (!(len > 0.0f)) return out;
    float dt = c0.stepIndex / len;
    int samples = int(std::ceil((t1 - t0) / dt - 0.5f));
    float depth0 = c0.camera.Depth(ray.o);
    float depthPerT = float(glm::dot(glm::dvec3(ray.d), c0.camera.forward));
    const bool dvr = c0.settings.mode == RenderMode::Dvr;
    const bool wantSurface = c0.settings.surfaceDepth;

    glm::vec4 acc(0.0f);
    float best = 0.0f;
    bool depthSet = false;
    // Mesh surfaces (integrator.h): DVR composites hits into acc; MIP closes the segment
    // MIP (acc) into `layers` before each hit.
    glm::vec4 layers(0.0f);
    size_t nextHit = 0;
    float hitDepth = kInfinity;
    bool hitDepthSet = false, opaque = false;
    for (int j = 0; j < samples; ++j) {
        float t = t0 + (float(j) + 0.5f) * dt;
        if (hits && nextHit < hits->hits.size() && hits->hits[nextHit].t < t) {
            if (dvr) {
                opaque =
                    CompositeSurfaceHits(hits, &nextHit, t, c0, &acc, &out, &out.depth, &depthSet);
            } else {
                CompositeOver(acc, &layers);
                acc = glm::vec4(0.0f);
                opaque = CompositeSurfaceHits(hits, &nextHit, t, c0, &layers, &out, &hitDepth,
                                              &hitDepthSet);
            }
            if (opaque) break;
        }
        glm::vec3 p = oIndex + t * dIndex;
        float depth = depth0 + t * depthPerT;
        for (const MarchContext &ctx : contexts) {
            GroupSample s = EvaluateSampleAny(ctx, p, ray.d);
            if (!s.contributes) continue;
            if (wantSurface && out.surfaceDepth == kInfinity &&
                s.t * s.t * ctx.tf.alpha >= kSurfaceAlpha)
                out.surfaceDepth = depth;
            if (dvr) {
                float transmit = 1.0f - acc.a;
                acc += transmit * s.color;
                if (!depthSet && acc.a > 0.5f) out.depth = depth, depthSet = true;
            } else {
                acc = glm::max(acc, s.color);
                if (s.t > best) best = s.t, out.depth = depth, out.maxValue = s.t;
            }
        }
        if (dvr && acc.a >= c0.settings.earlyTermination) {
            opaque = true;
            break;
        }
    }
    if (hits && dvr && !opaque)
        CompositeSurfaceHits(hits, &nextHit, kInfinity, c0, &acc, &out, &out.depth, &depthSet);
    if (hits && !dvr) {
        CompositeOver(acc, &layers);
        if (!opaque)
            CompositeSurfaceHits(hits, &nextHit, kInfinity, c0, &layers, &out, &hitDepth,
                                 &hitDepthSet);
        acc = layers;
        if (hitDepth < out.depth) out.depth = hitDepth;
    }
    out.rgba = acc;
    return out;
}

ChannelImage RenderDepthGroup(const std::vector<DepthGroupChannel> &channels, const Camera &camera,
                              const SurfaceLayer &layer) {
    std::vector<MarchContext> ctx = CommitDepthGroup(channels, camera);
    // Orthographic pixel rays: the meshes rasterized once for the frame (as
    // RenderChannelWithSurfaces), unless the caller's layer brings a raster for this camera.
    std::unique_ptr<PrimaryRaster> raster;
    const SurfaceLayer surfaces = WithRaster(layer, camera, &raster);
    const bool mip = ctx[0].settings.mode != RenderMode::Dvr;
    bool surface = false;
    for (const MarchContext &c : ctx) surface = surface || c.settings.surfaceDepth;
    if (surface)
        for (MarchContext &c : ctx) c.settings.surfaceDepth = true;
    // DVR groups the packet marcher takes (raymarch/packet_march.h): the same image.
    if (!ctx[0].settings.reference) {
        ChannelImage fast = RenderDepthGroupPacket(ctx, surfaces);
        if (fast.image.width > 0) return fast;
    }
    ChannelImage out(camera.width, camera.height, mip);
    if (surface) out.surfaceDepth.assign(out.image.PixelCount(), kInfinity);
    out.depthNear = ctx[0].depthNear;
    out.depthFar = ctx[0].depthFar;
    out.orthographic = camera.projection == Projection::Orthographic;
    ParallelForTiles(camera.width, camera.height, kTileSize, [&](ROI tile) {
        // Mesh surfaces: the tile's rays traced first (scratch reused per thread).
        thread_local std::vector<SurfaceHits> hits;
        if (surfaces.Active()) TraceTile(surfaces, camera, tile, &hits);
        for (int y = tile.y0; y < tile.y1; ++y)
            for (int x = tile.x0; x < tile.x1; ++x) {
                const SurfaceHits *h =
                    surfaces.Active() ? &hits[size_t(y - tile.y0) * tile.Width() + (x - tile.x0)]
                                      : nullptr;
                PixelResult px =
                    IntegrateRayDepthGroup(camera.GenerateRay(x + 0.5, y + 0.5), ctx, h);
                size_t i = out.image.Index(x, y);
                out.image.SetPixel(x, y, px.rgba);
                out.image.depth[i] = px.depth;
                if (mip) out.maxValue[i] = px.maxValue;
                if (surface) out.surfaceDepth[i] = px.surfaceDepth;
            }
    });
    return out;
}

}  // namespace fluoray
