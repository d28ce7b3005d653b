#include "render/scene_renderer.h"

#include <algorithm>
#include <memory>

#include "core/brick_layout.h"
#include "core/error.h"
#include "fluorender/blend_buffer.h"
#include "fluorender/frame.h"
#include "fluorender/slices.h"
#include "imagespace/colormap_mip.h"
#include "imagespace/composite.h"
#include "imagespace/shading_overlay.h"
#include "imagespace/shadow.h"
#include "imagespace/tone_map.h"
#include "raymarch/brick_march.h"
#include "raymarch/depth_group.h"
#include "raymarch/embree_scene.h"
#include "raymarch/integrator.h"
#include "raymarch/render.h"
#include "raymarch/surface_render.h"
#include "render/brick_cache.h"
#include "render/channel_marcher.h"
#include "render/stage_sink.h"

namespace fluoray {

namespace {

// A channel's voxels as the frame marches them: in memory, or, when the volume holds more
// voxel bytes than the memory budget, bricks read from its file (the out-of-core path,
// docs/out_of_core.md); `volume` then carries only the header (ShapeOnly).
struct ChannelVolume {
    const Volume *volume = nullptr;
    std::shared_ptr<const BrickSource> bricks;  // null: in memory
    std::shared_ptr<const Volume> shape;        // the header of a bricked volume
    std::vector<VoxelBox> layout;               // its bricks
    BrickCache *cache = nullptr;
    bool Bricked() const { return bricks != nullptr; }
    // The voxels of brick i with their ghosts.
    std::shared_ptr<const Volume> Brick(size_t i) const {
        const VoxelBox stored = WithGhost(layout[i], volume->size);
        if (Bricked()) return cache->Get(bricks, stored);
        return std::make_shared<const Volume>(CopyBox(*volume, stored));
    }
};

// The source of a volume the budget does not hold, or null (then: in memory).
std::shared_ptr<const BrickSource> OverBudget(VolumeProvider &volumes, const RenderOptions &options,
                                              const VolumeRef &ref, int frame) {
    // A marcher of its own (cluster/) reads its own bricks.
    if (options.memoryBudgetBytes == 0 || options.marcher) return nullptr;
    std::shared_ptr<const BrickSource> src = volumes.Bricks(ref, frame);
    if (!src || src->Resident() || src->Header().Bytes() <= options.memoryBudgetBytes)
        return nullptr;
    return src;
}

BrickCache &CacheOf(VolumeProvider &volumes, const RenderOptions &options) {
    if (!volumes.brickCache)
        volumes.brickCache = std::make_shared<BrickCache>(options.memoryBudgetBytes);
    else if (volumes.brickCache->Stats().budgetBytes != options.memoryBudgetBytes)
        volumes.brickCache->SetBudget(options.memoryBudgetBytes);
    return *volumes.brickCache;
}

ChannelVolume FetchChannel(VolumeProvider &volumes, const RenderOptions &options,
                           const VolumeRef &ref, int frame) {
    ChannelVolume cv;
    if (std::shared_ptr<const BrickSource> src = OverBudget(volumes, options, ref, frame)) {
        cv.cache = &CacheOf(volumes, options);
        const VolumeHeader h = cv.cache->Header(src);  // with its value range
        cv.shape = std::make_shared<const Volume>(ShapeOnly(h));
        cv.volume = cv.shape.get();
        cv.bricks = src;
        cv.layout =
            RegularBricks(h.size, BrickShapeFor(h, src->ChunkShape(), options.memoryBudgetBytes));
        return cv;
    }
    cv.volume = &volumes.Get(ref, frame);
    return cv;
}

// The one place that chooses how a channel is marched: in memory (the fast or reference
// marcher, with or without meshes, or the options' marcher), or brick by brick in
// visibility order. The two compose by precedence: under a marcher of its own (cluster/,
// whose provider hands each rank its SplitKd brick) no channel is bricked here
// (OverBudget), so the marcher always gets the whole volume's shape and the budget
// governs only marches in this process.
ChannelImage MarchVolume(const RenderOptions &options, const ChannelVolume &cv,
                         const TransferFunction &tf, const MarchSettings &ms, const Camera &camera,
                         const SurfaceLayer &surfaces) {
    if (cv.Bricked())
        return RenderChannelBricked(
            HeaderOf(*cv.volume), tf, ms, camera, cv.layout, [&](size_t i) { return cv.Brick(i); },
            surfaces);
    if (options.marcher) return options.marcher->March(*cv.volume, tf, ms, camera, surfaces);
    if (!surfaces.Active()) return RenderChannel(*cv.volume, tf, ms, camera);
    return RenderChannelWithSurfaces(*cv.volume, tf, ms, camera, surfaces);
}

// The same choice for a depth group (all its channels along shared sample positions):
// when any channel is bricked, every channel brick by brick on the first bricked
// channel's layout (channels in memory cut their bricks out of their volumes).
ChannelImage MarchGroup(const RenderOptions &options, const std::vector<DepthGroupChannel> &dg,
                        std::vector<ChannelVolume> *cvs, const Camera &camera,
                        const SurfaceLayer &surfaces) {
    const ChannelVolume *lead = nullptr;
    for (const ChannelVolume &cv : *cvs)
        if (cv.Bricked() && !lead) lead = &cv;
    if (lead) {
        const std::vector<VoxelBox> layout = lead->layout;
        for (ChannelVolume &cv : *cvs) cv.layout = layout;
        return RenderDepthGroupBricked(
            dg, camera, layout, [&](size_t c, size_t i) { return (*cvs)[c].Brick(i); }, surfaces);
    }
    if (options.marcher) return options.marcher->MarchDepthGroup(dg, camera, surfaces);
    return RenderDepthGroup(dg, camera, surfaces);
}

// The channel's march: its own settings, then the frame's (core/frame_setup.h).
MarchSettings ChannelMarch(const Scene &scene, const RenderOptions &options,
                           const FrameSetup &setup, const Channel &ch, const Volume &volume,
                           const Camera &camera) {
    MarchSettings ms;
    ms.reference = options.engine == Engine::Reference;
    ms.mode = ch.mode;
    ms.interpolation = ch.interpolation;
    ms.colormapSource = ch.colormap.source;
    ms.colormapLow = ch.colormap.low;
    ms.colormapHigh = ch.colormap.high;
    ms.colormapDvr = ch.mode == RenderMode::Dvr && ch.colormap.transferFunction;
    ms.colormapName = ch.colormap.name;
    ms.colormapInverse = ch.colormap.inverse ? -1.0f : 1.0f;
    ms.clip = ch.clip;
    ms.fog = scene.fog;
    if (setup.fogRange) {
        ms.fogEye = setup.fogEye;
        ms.fogStart = setup.fogStart;
        ms.fogEnd = setup.fogEnd;
    }
    ms.fluorenderGradient = setup.gradientZStep;
    if (setup.slices) {
        const FluoRenderSlicePlanes p =
            FluoRenderSlices(volume.size, glm::dvec3(volume.spacing), camera.forward);
        ms.sliceNormal = glm::vec3(p.normal);
        ms.sliceFar = float(p.far);
        ms.sliceSpacing = float(p.spacing);
    }
    if (setup.clipInset > 0.0f) {
        const glm::vec3 lo = glm::min(ch.clip.lo, ch.clip.hi);
        const glm::vec3 hi = glm::max(ch.clip.lo, ch.clip.hi);
        ms.clip.lo = lo + setup.clipInset;
        ms.clip.hi = glm::max(hi - setup.clipInset, ms.clip.lo);
    }
    ms.surfaceDepth = ch.shadow.enabled;
    return ms;
}

// The camera the marchers draw through: the view's window at marchScale times its size.
Camera MarchCamera(const FrameSetup &setup, const Camera &view) {
    Camera c = view;
    if (setup.marchScale != 1.0) {
        c.width = BlendBufferExtent(view.width, setup.marchScale);
        c.height = BlendBufferExtent(view.height, setup.marchScale);
    }
    return c;
}

TransferFunction MarchTf(const FrameSetup &setup, TransferFunction tf) {
    tf.sampleRate *= setup.sampleRateScale;
    return tf;
}

// The shadow's window depth range, when the frame sets one. Set before the resampling
// onto the view, which resamples the surface depth as that window depth.
ChannelImage WithShadowDepthRange(const FrameSetup &setup, ChannelImage marched) {
    if (setup.shadowFar > setup.shadowNear) {
        marched.depthNear = setup.shadowNear;
        marched.depthFar = setup.shadowFar;
    }
    return marched;
}

ChannelImage ToView(ChannelImage marched, const Camera &view) {
    if (marched.image.width == view.width && marched.image.height == view.height) return marched;
    return ResampleChannel(marched, view.width, view.height);
}

// Steps 3 (overlays) for one marched channel, leaving premultiplied RGBA. The marched
// image's buffers become the result where no pass needs a new one. `draw` names the
// draw's stage images (render/stage_sink.h).
Image ChannelOverlays(const Scene &scene, const RenderOptions &options, const FrameSetup &setup,
                      const Channel &ch, const ChannelVolume &cv, const Camera &camera,
                      ChannelImage marched, const std::string &draw) {
    const Volume &volume = *cv.volume;
    EmitMarch(options.stages, draw, marched);
    Image img;
    if (ch.mode != RenderMode::Cmip) img = std::move(marched.image);
    if (ch.mode == RenderMode::Cmip) {
        ColormapMipParams cp;
        cp.colormap = ch.colormap.name;
        cp.inverse = ch.colormap.inverse ? -1.0f : 1.0f;
        cp.color1 = EffectiveColor(ch.tf);
        cp.alphaPower = ch.tf.AlphaPower();
        // u was already mapped through the range by the marcher.
        img = ColormapMip(marched, cp);
        EmitColour(options.stages, draw + ".cmip", img);
    }
    if (ch.shadingOverlay && ch.mode != RenderMode::Dvr) {
        // The paper's section 4.4: the channel again as white, shaded, normal compositing.
        TransferFunction white = MarchTf(setup, ch.tf);
        white.color = glm::vec3(1.0f);
        white.luminance = 1.0f;
        white.shading = true;
        if (scene.fluorender.enabled) {
            // FluoRender draws it in its white-shading mode (VolumeData::SetMode(2)):
            // alpha 1, alpha enabled, no colour map.
            white.alpha = 1.0f;
            white.alphaEnabled = true;
        }
        MarchSettings ms = ChannelMarch(scene, options, setup, ch, volume, camera);
        ms.mode = RenderMode::Dvr;
        ms.colormapDvr = false;
        ms.surfaceDepth = false;
        const Camera marchCamera = MarchCamera(setup, camera);
        ChannelImage shaded =
            ToView(MarchVolume(options, cv, white, ms, marchCamera, SurfaceLayer{}), camera);
        EmitColour(options.stages, draw + ".shading_render", shaded.image);
        img = ShadingOverlay(img, shaded.image);
        EmitColour(options.stages, draw + ".shading", img);
    }
    if (ch.shadow.enabled) {
        ShadowParams sp;
        sp.darkness = ch.shadow.intensity;
        sp.zoom = float(setup.shadowZoom > 0.0 ? setup.shadowZoom : scene.camera.settings.zoom);
        ChannelImage withImg = std::move(marched);
        withImg.image = std::move(img);
        img = ShadowOverlay(withImg, sp);
        EmitShadow(options.stages, draw, withImg, sp, img);
    }
    return img;
}

Image ToneMapped(const RenderOptions &options, const std::string &draw, Image img,
                 const ToneParams &tone) {
    if (tone == ToneParams{}) {  // the identity: skip the pyramid
        EmitTone(options.stages, draw, img, tone, img);
        return img;
    }
    Image toned = ToneMap(img, tone);
    EmitTone(options.stages, draw, img, tone, toned);
    return toned;
}

// *back = front over (or plus) *back, in place: one pass, no new image.
void CombineInto(GroupMode mode, const Image &front, Image *back) {
    const bool same =
        mode == GroupMode::Layered ? Over(*back, front, *back) : Add(*back, front, *back);
    if (!same) throw Error("layer images differ in size");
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

ChannelImage MarchChannel(const RenderOptions &options, const FrameSetup &setup,
                          const ChannelVolume &cv, const TransferFunction &tf,
                          const MarchSettings &ms, const Camera &view, ViewSurfaces *meshes) {
    const Camera camera = MarchCamera(setup, view);
    const SurfaceLayer surfaces = meshes->Active() ? meshes->Next(camera) : SurfaceLayer{};
    return ToView(WithShadowDepthRange(
                      setup, MarchVolume(options, cv, MarchTf(setup, tf), ms, camera, surfaces)),
                  view);
}

// `layer` names the group's stage images: "l<L>", or "view" for the view's depth march.
Image RenderGroup(const Scene &scene, const RenderOptions &options, const FrameSetup &setup,
                  const Group &g, VolumeProvider &volumes, const Camera &camera,
                  ViewSurfaces *meshes, const std::string &layer) {
    std::vector<const Channel *> visible;
    std::vector<std::string> draws;  // each visible channel's stage name
    for (size_t i = 0; i < g.channels.size(); ++i)
        if (g.channels[i].visible) {
            visible.push_back(&g.channels[i]);
            draws.push_back(layer + ".c" + std::to_string(i));
        }
    if (visible.empty()) return Image(camera.width, camera.height);

    // FluoRender draws a depth-mode group with its multi-volume renderer, whatever the
    // number of volumes, in one "over" blend: a MIP volume there is its DVR with the
    // plain MIP's settings (VolumeData::SetMode(1): alpha 1, thresholds 0 and 1, no
    // boundary, colour value 1; γ3 and offset kept), and a colour-mapped MIP its
    // colour-mapped DVR (MultiVolumeRenderer::draw_polygons_vol).
    std::vector<Channel> asDrawn;
    if (g.mode == GroupMode::Depth && scene.fluorender.enabled) {
        for (const Channel *c : visible) {
            Channel d = *c;
            if (d.mode != RenderMode::Dvr) {
                d.colormap.transferFunction = d.mode == RenderMode::Cmip;
                d.mode = RenderMode::Dvr;
                d.tf.alpha = 1.0f;
                d.tf.low = 0.0f;
                d.tf.high = 1.0f;
                d.tf.boundary = 0.0f;
                d.tf.softness = 0.0f;
                d.tf.luminance = 1.0f;
            }
            asDrawn.push_back(d);
        }
        visible.clear();
        for (const Channel &c : asDrawn) visible.push_back(&c);
    }

    if (g.mode == GroupMode::Depth && (visible.size() > 1 || !asDrawn.empty())) {
        std::vector<DepthGroupChannel> dg;
        std::vector<ChannelVolume> cvs;
        for (const Channel *c : visible) {
            cvs.push_back(FetchChannel(volumes, options, c->source, FrameOf(scene, *c)));
            const Volume &vol = *cvs.back().volume;
            dg.push_back({&vol, MarchTf(setup, c->tf),
                          ChannelMarch(scene, options, setup, *c, vol, camera)});
        }
        const Camera marchCamera = MarchCamera(setup, camera);
        const SurfaceLayer surfaces = meshes->Next(marchCamera);
        ChannelImage marched = ToView(
            WithShadowDepthRange(setup, MarchGroup(options, dg, &cvs, marchCamera, surfaces)),
            camera);
        // Group overlays: the first channel's shadow settings stand for the group.
        Channel proxy = *visible[0];
        proxy.mode = visible[0]->mode;
        proxy.shadingOverlay = false;
        proxy.shadow.enabled = false;
        for (const Channel *c : visible)
            if (c->shadow.enabled) proxy.shadow = c->shadow;
        return ToneMapped(options, layer,
                          ChannelOverlays(scene, options, setup, proxy, cvs[0], camera,
                                          std::move(marched), layer),
                          g.tone);
    }

    // Layered or composite: each channel alone. Over runs back to front so that the
    // first channel in the list ends up in front.
    std::vector<Image> images;
    for (size_t i = 0; i < visible.size(); ++i) {
        const Channel *c = visible[i];
        const ChannelVolume cv = FetchChannel(volumes, options, c->source, FrameOf(scene, *c));
        ChannelImage marched = MarchChannel(
            options, setup, cv, c->tf, ChannelMarch(scene, options, setup, *c, *cv.volume, camera),
            camera, meshes);
        images.push_back(ToneMapped(
            options, draws[i],
            ChannelOverlays(scene, options, setup, *c, cv, camera, std::move(marched), draws[i]),
            g.tone));
    }
    Image result = std::move(images.back());
    for (size_t i = images.size() - 1; i-- > 0;) CombineInto(g.mode, images[i], &result);
    EmitColour(options.stages, layer + ".group", result);
    return result;
}

// The frame's setup: FluoRender's for its projects (fluorender/frame.h), else the spec's.
FrameSetup SetUpFrame(const Scene &scene, VolumeProvider &volumes, const RenderOptions &options,
                      const Camera &camera) {
    FrameSetup setup;
    setup.camera = camera;
    if (!scene.fluorender.enabled) return setup;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels)
            if (g.visible && c.visible) {
                // FluoRender's frame set-up picks voxels (its pinned centre): in memory only.
                if (std::shared_ptr<const BrickSource> src =
                        OverBudget(volumes, options, c.source, FrameOf(scene, c)))
                    throw FileError(
                        src->Name(),
                        "FluoRender projects are rendered in memory, and this volume (" +
                            std::to_string(src->Header().Bytes() >> 20) +
                            " MiB) exceeds the memory budget (" +
                            std::to_string(options.memoryBudgetBytes >> 20) +
                            " MiB); raise --memory-mb");
                return FluoRenderFrameSetup(scene, c, volumes.Get(c.source, FrameOf(scene, c)),
                                            camera);
            }
    return setup;
}

}  // namespace

const Mesh &VolumeProvider::GetMesh(const std::string &file) {
    throw FileError(file, "this renderer was given no mesh reader");
}

DatasetInfo VolumeProvider::Info(const std::string &file) {
    throw FileError(file, "this renderer was given no file reader");
}

std::shared_ptr<const BrickSource> VolumeProvider::Bricks(const VolumeRef &, int) {
    return nullptr;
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

Box SceneBounds(const Scene &scene, VolumeProvider &volumes, const RenderOptions &options) {
    Box b;
    bool any = false;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels) {
            if (!c.visible || !g.visible) continue;
            const std::shared_ptr<const BrickSource> src =
                OverBudget(volumes, options, c.source, FrameOf(scene, c));
            Box v = src ? ShapeOnly(src->Header()).WorldBounds()
                        : volumes.Get(c.source, FrameOf(scene, c)).WorldBounds();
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
    volumes.BeginFrame(scene);
    if (volumes.brickCache) volumes.brickCache->NextFrame();
    const FrameSetup setup = SetUpFrame(
        scene, volumes, options, SceneCameraFor(scene, SceneBounds(scene, volumes, options)));
    const Camera &camera = setup.camera;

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

    Image combined;
    if (scene.mode == GroupMode::Depth) {
        // The whole view in depth mode: every visible channel in one shared march.
        Group all;
        all.mode = GroupMode::Depth;
        for (const Group &g : scene.layers)
            if (g.visible)
                for (const Channel &c : g.channels) all.channels.push_back(c);
        // FluoRender tone-maps a depth-mode group's image with its last visible volume's
        // keys (DrawVolumesMulti takes list[0], and DrawVolumes lists a group's volumes
        // last first); the spec's depth view has no group tone.
        all.tone = ToneParams{};
        if (scene.fluorender.enabled)
            for (const Group &g : scene.layers)
                if (g.visible)
                    for (const Channel &c : g.channels)
                        if (c.visible) all.tone = g.tone;
        combined = RenderGroup(scene, options, setup, all, volumes, camera, &meshes, "view");
    } else {
        std::vector<Image> groups;
        for (size_t l = 0; l < scene.layers.size(); ++l)
            if (scene.layers[l].visible)
                groups.push_back(RenderGroup(scene, options, setup, scene.layers[l], volumes,
                                             camera, &meshes, "l" + std::to_string(l)));
        if (groups.empty()) {
            combined = Image(camera.width, camera.height);
        } else {
            combined = std::move(groups.back());
            for (size_t i = groups.size() - 1; i-- > 0;)
                CombineInto(scene.mode, groups[i], &combined);
        }
    }
    EmitColour(options.stages, "view.combined", combined);
    // In place: the view pass reads each row before it writes it.
    if (!ViewPass(combined, combined, scene.viewTone, scene.background))
        throw Error("ViewPass: malformed image");
    if (options.stages) options.stages->Add(ColourStage("final", combined, StageKind::Final));
    return combined;
}

}  // namespace fluoray
