// Scene: what to render, independent of how files are read. A view holds the camera, the
// image size and background, the view-level tone pass, the mode that combines its
// layers, and an ordered list of layers; a layer is a group of channels (a bare channel
// is a group of one, marked as such so scene files keep their shape). Every parameter
// has FluoRender 2.26's shipped default (spec section 1, 4, 6).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/box.h"
#include "core/camera.h"
#include "core/colormap.h"
#include "core/mesh.h"
#include "core/render_mode.h"
#include "core/tone_params.h"
#include "core/transfer_function.h"
#include "core/volume.h"

namespace fluoray {

// How the members of a group (or the groups of a view) are combined (spec section 6).
enum class GroupMode {
    Depth,      // one march, all channels sampled at the same positions, per-step over
    Layered,    // each channel alone, then "over" in layer order
    Composite,  // each channel alone, then added (unclamped)
};
const char *GroupModeName(GroupMode mode);
bool ParseGroupMode(const char *name, GroupMode *mode);

// Which voxels a channel shows: a channel of a data file at a time point.
struct VolumeRef {
    std::string file;  // absolute, or relative to the scene file (resolved on load)
    int channel = 0;
    int frame = -1;  // −1: the view's frame
    // Voxel size overriding the file's (a FluoRender project's `res`); (0, 0, 0): the file's.
    glm::dvec3 spacing{0.0};
    // The image of a multi-series file (LIF images, CZI scenes): a 0-based index or a
    // name, as `fluoray info` lists them; "": the command's --series, else the first.
    std::string series;
    bool operator==(const VolumeRef &) const = default;
};

struct ColormapSettings {
    ColormapName name = ColormapName::Rainbow;
    bool inverse = false;  // FluoRender's inv = −1
    float low = 0.0f, high = 1.0f;
    ColormapSource source = ColormapSource::Intensity;
    // DVR only: the map colours every sample (spec section 3, "colour map as transfer
    // function"; FluoRender's colormap_mode = 1 in DVR), by intensity.
    bool transferFunction = false;
    bool operator==(const ColormapSettings &) const = default;
};

struct ShadowSettings {
    bool enabled = false;
    float intensity = 0.67f;  // darkness, UI 0–1
    bool operator==(const ShadowSettings &) const = default;
};

struct Channel {
    std::string name;
    VolumeRef source;
    TransferFunction tf;
    RenderMode mode = RenderMode::Dvr;
    Interpolation interpolation = Interpolation::Linear;
    ColormapSettings colormap;
    bool shadingOverlay = false;  // MIP modes: multiply by a shaded white render
    ShadowSettings shadow;
    Box clip{glm::vec3(0.0f), glm::vec3(1.0f)};  // fractions of the volume per axis
    bool visible = true;
    bool operator==(const Channel &) const = default;
};

struct Group {
    std::string name;
    GroupMode mode = GroupMode::Composite;
    ToneParams tone;
    // Names of TransferFunction parameters (scene-file spelling, e.g. "gamma3d", "alpha")
    // whose value the first channel of the group gives to all of them.
    std::vector<std::string> links;
    std::vector<Channel> channels;
    bool bareChannel = false;  // a layer that is one channel, not a group
    bool visible = true;
    bool operator==(const Group &) const = default;
};

// A mesh shown with the volumes (spec section 9): its file, look, transform, visibility.
// The mesh is composited into the ray integral at its depth (raymarch/embree_scene.h).
struct MeshLayer {
    std::string name;
    std::string file;  // OBJ, PLY or STL; absolute, or relative to the scene file
    MeshLook look;     // colour, alpha 0.7, ambient, specular, shininess (core/mesh.h)
    MeshTransform transform;
    bool visible = true;
    bool operator==(const MeshLayer &) const = default;
};

struct SceneCamera {
    CameraSettings settings;
    // Look-at form instead of the orbit: used when lookAt is true.
    bool lookAt = false;
    glm::dvec3 eye{0.0}, target{0.0}, up{0.0, -1.0, 0.0};
    double orthoHeight = 0.0;  // look-at orthographic window height; 0 = frame the volume
    bool operator==(const SceneCamera &o) const {
        return settings.angles.azimuth == o.settings.angles.azimuth &&
               settings.angles.elevation == o.settings.angles.elevation &&
               settings.angles.roll == o.settings.angles.roll && settings.zoom == o.settings.zoom &&
               settings.projection == o.settings.projection &&
               settings.fovYDeg == o.settings.fovYDeg && lookAt == o.lookAt && eye == o.eye &&
               target == o.target && up == o.up && orthoHeight == o.orthoHeight;
    }
};

// Behaviours of FluoRender 2.26 that differ from the spec, followed only when rendering
// one of its projects (io/vrp.h sets them, fluorender/frame.h turns them into each
// frame's set-up; docs/fluorender-fidelity.md gives the evidence). With enabled = false, every
// scene that is not a .vrp, the spec holds.
struct FluoRenderCompat {
    bool enabled = false;
    // FluoRender's eye (world). Its fog measures depth as |eye-space z| from this point
    // and ramps over the |z| of the first channel's clipped box's extremes
    // (VRenderGLView::CalcFogRange), not from the box's nearest to farthest depth.
    glm::dvec3 eye{0.0};
    // The pinned rotation centre: with pin (pin_rot_center = 1), or autoPin and a
    // displayed zoom above 10 (scale through scale_mode and radius), the voxel under the
    // canvas centre is picked in the first channel at render time
    // (fluorender/pick.h, FluoRenderPick), the view re-centred on it when that
    // moves the object by more than ten voxels, and the fog starts at its depth.
    bool pin = false;
    bool autoPin = false;
    int scaleMode = 0;
    double scale = 1.0, radius = 0.0;
    glm::dvec3 origin{0.0};  // the world point at the view's rotation centre before the pin
    // The gradient's z step is min(1/nx, 1/nz) in texture units (VOL_GRAD_COMPUTE), not
    // one voxel (MarchSettings::fluorenderGradient).
    bool gradientZStep = false;
    // Each volume is drawn into FluoRender's blend buffer, int(n·s + 0.5) pixels for an
    // n-pixel canvas, s = clamp(1/zoomData, 0.5, 2), and magnified (or reduced) onto the
    // canvas by a GL_LINEAR lookup (fluorender/blend_buffer.h); the shadow's depth pass too.
    bool blendBuffer = false;
    // Draw as FluoRender's interactive draw (VolumeRenderer::draw_volume with imode_ and
    // adaptive_): the blend buffer `blend_int`, s = clamp(1/zoomData, 0.1, 1), and the
    // interactive sampling rate irate_ = rate/2 (set_sampling_rate), for the colour and
    // the shadow's depth pass alike. FluoRender's movie export draws its frames this way
    // (VMovieView::SetRendering calls VRenderView::RefreshGL(), interactive by default);
    // io/vrp.h says when a project's reference frames were captured so.
    bool interactive = false;
    // The view's clip distances (nearclip, farclip; 0 when not given). The shadow's depth
    // pass stores window depth over FluoRender's projection: orthographic from −farclip/100
    // to farclip, perspective from nearclip to farclip, in front of its eye.
    double nearClip = 0.0, farClip = 0.0;
    bool operator==(const FluoRenderCompat &) const = default;
};

struct Scene {
    int version = 1;
    int width = 512, height = 512;
    int frame = 0;
    SceneCamera camera;
    glm::vec3 background{0.0f};
    GroupMode mode = GroupMode::Composite;  // how the layers are combined
    // FluoRender's view-level pass: brightness ≈ 1.135, Γ = 1, H = 0 (spec section 4).
    ToneParams viewTone{1.0f, 1.135f, 0.0f};
    float fog = 0.0f;  // depth attenuation intensity, 0 = off
    std::vector<Group> layers;
    std::vector<MeshLayer> meshes;
    FluoRenderCompat fluorender;  // FluoRender compatibility (.vrp projects only)
    bool operator==(const Scene &) const = default;
};

// Copies the linked parameters of each group's first channel to the others.
void ApplyLinks(Scene &scene);

// Names accepted in Group::links.
bool IsLinkableParameter(const std::string &name);

// FluoRender's default colours: one channel white; several red, green, blue, then white.
glm::vec3 DefaultChannelColor(int channel, int channelCount);

}  // namespace fluoray
