#include "render/scene_renderer.h"

#include <algorithm>
#include <memory>

#include "core/error.h"
#include "core/fluorender_camera.h"
#include "imagespace/colormap_mip.h"
#include "imagespace/composite.h"
#include "imagespace/shading_overlay.h"
#include "imagespace/shadow.h"
#include "imagespace/tone_map.h"
#include "raymarch/depth_group.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"
#include "raymarch/render.h"
#include "raymarch/surface_render.h"
#include "render/blend_buffer.h"

namespace fluoray {

namespace {

// `volume` and `camera` decide FluoRender's slice spacing (compatibility path only).
MarchSettings ChannelMarch(const Scene &scene, const RenderOptions &options, const Channel &ch,
                           const Volume &volume, const Camera &camera) {
    MarchSettings ms;
    ms.reference = options.engine == Engine::Reference;
    ms.mode = ch.mode;
    ms.interpolation = ch.interpolation;
    ms.colormapSource = ch.colormap.source;
    ms.colormapLow = ch.colormap.low;
    ms.colormapHigh = ch.colormap.high;
    ms.clip = ch.clip;
    ms.fog = scene.fog;
    if (scene.fluorender.enabled) {
        ms.fogEye = scene.fluorender.fogEye;
        ms.fogStart = scene.fluorender.fogStart;
        ms.fogEnd = scene.fluorender.fogEnd;
        ms.fluorenderGradient = scene.fluorender.gradientZStep;
        // The interactive draw samples at irate_ = rate/2 (MarchTf): one step per voxel,
        // where fluoray's samples would sit at one place in every voxel. FluoRender's
        // view-aligned slices are FluoRenderSliceDensity times denser, with the opacity
        // exponent still 1/rate (docs/fluorender-fidelity.md: why only this draw).
        if (scene.fluorender.interactive)
            ms.stepScale = float(
                FluoRenderSliceDensity(volume.size, glm::dvec3(volume.spacing), camera.forward));
        // A pixel centre on a clip face (an axis-aligned view framed so that a face
        // projects onto a column of centres, clip_z) is a tie: the spec's box keeps the
        // ray lying in the face, FluoRender's rounding left both such columns unlit. An
        // inset of 1e-5 of the extent makes ties fall outside and moves nothing else.
        glm::vec3 lo = glm::min(ch.clip.lo, ch.clip.hi), hi = glm::max(ch.clip.lo, ch.clip.hi);
        ms.clip.lo = lo + 1e-5f;
        ms.clip.hi = glm::max(hi - 1e-5f, ms.clip.lo);
    }
    ms.surfaceDepth = ch.shadow.enabled;
    return ms;
}

// FluoRender compatibility (FluoRenderCompat::blendScale, render/blend_buffer.h): the
// marchers draw at the blend buffer's size, the same window; the result is resampled to
// the view's size before the image-space steps, as FluoRender's GL_LINEAR lookup does.
Camera MarchCamera(const Scene &scene, const Camera &view) {
    Camera c = view;
    if (scene.fluorender.enabled && scene.fluorender.blendScale != 1.0) {
        c.width = BlendBufferExtent(view.width, scene.fluorender.blendScale);
        c.height = BlendBufferExtent(view.height, scene.fluorender.blendScale);
    }
    return c;
}

// FluoRender compatibility: an interactive draw samples at irate_ = rate/2
// (VolumeRenderer::set_sampling_rate), its colour and its shadow depth pass alike.
TransferFunction MarchTf(const Scene &scene, TransferFunction tf) {
    if (scene.fluorender.enabled && scene.fluorender.interactive) tf.sampleRate *= 0.5f;
    return tf;
}

// FluoRender compatibility: the shadow's window depth spans FluoRender's projection, not
// the clip box (FluoRenderCompat::shadowNear/shadowFar). Set before the blend buffer's
// lookup, which resamples the surface depth as that window depth.
ChannelImage WithShadowDepthRange(const Scene &scene, ChannelImage marched) {
    const FluoRenderCompat &fc = scene.fluorender;
    if (fc.enabled && fc.shadowFar > fc.shadowNear) {
        marched.depthNear = fc.shadowNear;
        marched.depthFar = fc.shadowFar;
    }
    return marched;
}

ChannelImage ToView(ChannelImage marched, const Camera &view) {
    if (marched.image.width == view.width && marched.image.height == view.height) return marched;
    return ResampleChannel(marched, view.width, view.height);
}

// Steps 3 (overlays) for one marched channel, leaving premultiplied RGBA.
Image ChannelOverlays(const Scene &scene, const RenderOptions &options, const Channel &ch,
                      const Volume &volume, const Camera &camera, const ChannelImage &marched) {
    Image img = marched.image;
    if (ch.mode == RenderMode::Cmip) {
        ColormapMipParams cp;
        cp.colormap = ch.colormap.name;
        cp.inverse = ch.colormap.inverse ? -1.0f : 1.0f;
        cp.color1 = EffectiveColor(ch.tf);
        cp.alphaPower = ch.tf.AlphaPower();
        // u was already mapped through the range by the marcher.
        img = ColormapMip(marched, cp);
    }
    if (ch.shadingOverlay && ch.mode != RenderMode::Dvr) {
        // The paper's section 4.4: the channel again as white, shaded, normal compositing.
        TransferFunction white = MarchTf(scene, ch.tf);
        white.color = glm::vec3(1.0f);
        white.luminance = 1.0f;
        white.shading = true;
        MarchSettings ms = ChannelMarch(scene, options, ch, volume, camera);
        ms.mode = RenderMode::Dvr;
        ms.surfaceDepth = false;
        ChannelImage shaded =
            ToView(RenderChannel(volume, white, ms, MarchCamera(scene, camera)), camera);
        img = ShadingOverlay(img, shaded.image);
    }
    if (ch.shadow.enabled) {
        ShadowParams sp;
        sp.darkness = ch.shadow.intensity;
        sp.zoom = float(scene.camera.settings.zoom);
        // FluoRender's shadow filter takes max(scale, 1) as its zoom (DrawOLShadows).
        if (scene.fluorender.enabled) sp.zoom = float(std::max(scene.fluorender.scale, 1.0));
        ChannelImage withImg = marched;
        withImg.image = img;
        img = ShadowOverlay(withImg, sp);
    }
    return img;
}

Image ToneMapped(const Image &img, const ToneParams &tone) {
    if (tone == ToneParams{}) return img;  // the identity: skip the pyramid
    return ToneMap(img, tone);
}

Image Combine(GroupMode mode, const Image &front, const Image &back) {
    return mode == GroupMode::Layered ? Over(front, back) : Add(front, back);
}

int FrameOf(const Scene &scene, const Channel &ch) {
    return ch.source.frame >= 0 ? ch.source.frame : scene.frame;
}

// Meshes (spec section 9): the first march of the view composites them in colour, every
// later one lets them occlude only (raymarch/embree_scene.h, SurfaceLayer), so a mesh is
// seen once in layered and composite views and hides what lies behind it in each channel.
// An orthographic view's meshes are rasterized once for all its marches (every channel's
// march camera is the view's), not once per channel.
struct ViewSurfaces {
    const EmbreeScene *scene = nullptr;
    bool shown = false;                     // a march has composited them in colour
    std::unique_ptr<PrimaryRaster> raster;  // for the last march camera that had one

    bool Active() const { return scene && !scene->Empty(); }
    // The layer of the next march, seen through `camera`.
    SurfaceLayer Next(const Camera &camera) {
        if (!Active()) return SurfaceLayer{};
        const SurfaceLayer s =
            WithRaster(SurfaceLayer{scene, shown, raster.get()}, camera, &raster);
        shown = true;
        return s;
    }
};

ChannelImage MarchChannel(const Scene &scene, const Volume &vol, const TransferFunction &tf,
                          const MarchSettings &ms, const Camera &view, ViewSurfaces *meshes) {
    const Camera camera = MarchCamera(scene, view);
    const TransferFunction marchTf = MarchTf(scene, tf);
    if (!meshes->Active())
        return ToView(WithShadowDepthRange(scene, RenderChannel(vol, marchTf, ms, camera)), view);
    return ToView(WithShadowDepthRange(scene, RenderChannelWithSurfaces(vol, marchTf, ms, camera,
                                                                        meshes->Next(camera))),
                  view);
}

Image RenderGroup(const Scene &scene, const RenderOptions &options, const Group &g,
                  VolumeProvider &volumes, const Camera &camera, ViewSurfaces *meshes) {
    std::vector<const Channel *> visible;
    for (const Channel &c : g.channels)
        if (c.visible) visible.push_back(&c);
    Image result(camera.width, camera.height);
    if (visible.empty()) return result;

    if (g.mode == GroupMode::Depth && visible.size() > 1) {
        std::vector<DepthGroupChannel> dg;
        for (const Channel *c : visible) {
            const Volume &vol = volumes.Get(c->source, FrameOf(scene, *c));
            dg.push_back(
                {&vol, MarchTf(scene, c->tf), ChannelMarch(scene, options, *c, vol, camera)});
        }
        const Camera marchCamera = MarchCamera(scene, camera);
        ChannelImage marched =
            ToView(WithShadowDepthRange(
                       scene, RenderDepthGroup(dg, marchCamera, meshes->Next(marchCamera))),
                   camera);
        // Group overlays: the first channel's shadow settings stand for the group.
        Channel proxy = *visible[0];
        proxy.mode = visible[0]->mode;
        proxy.shadingOverlay = false;
        proxy.shadow.enabled = false;
        for (const Channel *c : visible)
            if (c->shadow.enabled) proxy.shadow = c->shadow;
        Image img = ChannelOverlays(scene, options, proxy, *dg[0].volume, camera, marched);
        return ToneMapped(img, g.tone);
    }

    // Layered or composite: each channel alone. Over runs back to front so that the
    // first channel in the list ends up in front.
    std::vector<Image> images;
    for (const Channel *c : visible) {
        const Volume &vol = volumes.Get(c->source, FrameOf(scene, *c));
        ChannelImage marched = MarchChannel(
            scene, vol, c->tf, ChannelMarch(scene, options, *c, vol, camera), camera, meshes);
        images.push_back(
            ToneMapped(ChannelOverlays(scene, options, *c, vol, camera, marched), g.tone));
    }
    result = images.back();
    for (size_t i = images.size() - 1; i-- > 0;) result = Combine(g.mode, images[i], result);
    return result;
}

// FluoRender compatibility (core/scene.h, FluoRenderCompat): the pinned centre moves the
// camera and starts the fog; the fog ramps over the first channel's clipped box.
void ApplyFluoRenderView(Scene &scene, VolumeProvider &volumes, Camera *camera) {
    FluoRenderCompat &fc = scene.fluorender;
    const Channel *first = nullptr;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels)
            if (!first && g.visible && c.visible) first = &c;
    if (!first) return;
    const Volume &vol = volumes.Get(first->source, FrameOf(scene, *first));
    // The displayed zoom (VRenderView::UpdateScaleFactor): scale_mode 1 and 2 divide by
    // the 1:1 zoom 2·radius/(spacing.y·height), 2 also by spacing.x.
    double shown = fc.scale;
    double oneToOne = 2.0 * fc.radius / (vol.spacing.y * double(camera->height));
    if (fc.scaleMode >= 1 && oneToOne > 0.0) shown /= oneToOne;
    if (fc.scaleMode == 2) shown /= vol.spacing.x;
    fc.blendScale = fc.blendBuffer ? FluoRenderBlendScale(fc.scale, fc.radius, vol.spacing.y,
                                                          camera->height, fc.interactive)
                                   : 1.0;
    glm::dvec3 eye = fc.eye, pin(0.0);
    // The pick's threshold is 0.8 × the alpha FluoRender reads back at the canvas centre,
    // which was 0 in every reference render: the first voxel with any opacity is taken.
    bool pinned = (fc.pin || (fc.autoPin && shown > 10.0)) &&
                  FluoRenderPick(vol, first->tf, first->mode != RenderMode::Dvr, first->clip,
                                 *camera, 0.0, &pin);
    // FluoRender moves the object only when that moves it by more than ten voxels.
    if (pinned && glm::length(pin - fc.origin) > 10.0 * vol.spacing.x) {
        camera->position += pin - fc.origin;
        eye += pin - fc.origin;
    }
    float eyeDepth = camera->Depth(glm::vec3(eye));
    // The shadow's depth pass stores window depth over FluoRender's projection
    // (HandleProjection: glm::ortho(..., −farclip/100, farclip), or perspective from
    // nearclip to farclip), measured from its eye; +infinity (no sample) reads 1.
    if (fc.farClip > 0.0) {
        bool ortho = camera->projection == Projection::Orthographic;
        fc.shadowNear = eyeDepth + float(ortho ? -fc.farClip / 100.0 : fc.nearClip);
        fc.shadowFar = eyeDepth + float(fc.farClip);
    }
    if (scene.fog <= 0.0f) return;
    Box world = vol.WorldBounds();
    glm::vec3 lo = glm::clamp(glm::min(first->clip.lo, first->clip.hi), 0.0f, 1.0f);
    glm::vec3 hi = glm::clamp(glm::max(first->clip.lo, first->clip.hi), 0.0f, 1.0f);
    float dMin = kInfinity, dMax = -kInfinity;
    for (int c = 0; c < 8; ++c) {
        glm::vec3 f((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
        float d = camera->Depth(world.lo + f * world.Size()) - eyeDepth;
        dMin = std::min(dMin, d), dMax = std::max(dMax, d);
    }
    // |z| of the two extremes: with the eye inside the box's depth range the range folds.
    fc.fogEye = eyeDepth;
    fc.fogStart = std::min(std::fabs(dMin), std::fabs(dMax));
    fc.fogEnd = std::max(std::fabs(dMin), std::fabs(dMax));
    if (pinned) {
        float p = camera->Depth(glm::vec3(pin)) - eyeDepth;
        if (p > fc.fogStart && p < fc.fogEnd) fc.fogStart = p;
    }
}

}  // namespace

const Mesh &VolumeProvider::GetMesh(const std::string &file) {
    throw FileError(file, "this renderer was given no mesh reader");
}

DatasetInfo VolumeProvider::Info(const std::string &file) {
    throw FileError(file, "this renderer was given no file reader");
}

Camera SceneCameraFor(const Scene &scene, const Box &bounds) {
    const SceneCamera &sc = scene.camera;
    if (!sc.lookAt) return OrbitCamera(bounds, sc.settings, scene.width, scene.height);
    double size = sc.settings.projection == Projection::Orthographic
                      ? (sc.orthoHeight > 0.0 ? sc.orthoHeight : double(bounds.Size().y))
                      : sc.settings.fovYDeg;
    return LookAtCamera(sc.eye, sc.target, sc.up, sc.settings.projection, size, scene.width,
                        scene.height);
}

Box SceneBounds(const Scene &scene, VolumeProvider &volumes) {
    Box b;
    bool any = false;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels) {
            if (!c.visible || !g.visible) continue;
            Box v = volumes.Get(c.source, FrameOf(scene, c)).WorldBounds();
            b.lo = any ? glm::min(b.lo, v.lo) : v.lo;
            b.hi = any ? glm::max(b.hi, v.hi) : v.hi;
            any = true;
        }
    if (!any) throw Error("scene has no visible channel");
    return b;
}

Image RenderScene(const Scene &sceneIn, VolumeProvider &volumes, const RenderOptions &options) {
    Scene scene = sceneIn;
    ApplyLinks(scene);
    Camera camera = SceneCameraFor(scene, SceneBounds(scene, volumes));
    if (scene.fluorender.enabled) ApplyFluoRenderView(scene, volumes, &camera);

    // The meshes of the view, in world space, as one BVH: built once for this mesh set
    // and kept by the provider for the next frame (a movie's frames share it).
    std::vector<MeshLayer> shown;
    for (const MeshLayer &m : scene.meshes)
        if (m.visible) shown.push_back(m);
    VolumeProvider::MeshSceneCache &cache = volumes.meshSceneCache;
    if (shown.empty()) {
        cache = {};
    } else if (!cache.scene || cache.layers != shown) {
        std::vector<Mesh> meshes;
        for (const MeshLayer &m : shown) {
            Mesh mesh = volumes.GetMesh(m.file);
            if (!m.name.empty()) mesh.name = m.name;
            mesh.look = m.look;
            mesh.transform = m.transform;
            meshes.push_back(std::move(mesh));
        }
        cache.scene.reset();  // one BVH in memory at a time
        cache.scene = std::make_shared<const EmbreeScene>(meshes);
        cache.layers = shown;
    }
    const std::shared_ptr<const EmbreeScene> meshScene = cache.scene;
    ViewSurfaces meshes;
    meshes.scene = meshScene.get();

    Image combined(camera.width, camera.height);
    if (scene.mode == GroupMode::Depth) {
        // The whole view in depth mode: every visible channel in one shared march.
        Group all;
        all.mode = GroupMode::Depth;
        for (const Group &g : scene.layers)
            if (g.visible)
                for (const Channel &c : g.channels) all.channels.push_back(c);
        all.tone = ToneParams{};
        combined = RenderGroup(scene, options, all, volumes, camera, &meshes);
    } else {
        std::vector<Image> groups;
        for (const Group &g : scene.layers)
            if (g.visible)
                groups.push_back(RenderGroup(scene, options, g, volumes, camera, &meshes));
        if (!groups.empty()) {
            combined = groups.back();
            for (size_t i = groups.size() - 1; i-- > 0;)
                combined = Combine(scene.mode, groups[i], combined);
        }
    }
    return ViewPass(combined, scene.viewTone, scene.background);
}

}  // namespace fluoray
