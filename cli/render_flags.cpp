#include "cli/render_flags.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "api/auto_contrast.h"
#include "api/default_scene.h"
#include "api/open_scene.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/exr.h"
#include "io/image_io.h"

namespace fluoray::cli {

namespace {

glm::vec3 Components(const std::vector<float> &v, const char *flag, float lo, float hi) {
    if (v.size() != 1 && v.size() != 3)
        throw Error(std::string(flag) + ": give one value or R,G,B");
    glm::vec3 c = v.size() == 1 ? glm::vec3(v[0]) : glm::vec3(v[0], v[1], v[2]);
    for (int i = 0; i < 3; ++i)
        if (!(c[i] >= lo && c[i] <= hi))
            throw Error(std::string(flag) + ": " + std::to_string(c[i]) + " is outside " +
                        std::to_string(lo) + " to " + std::to_string(hi));
    return c;
}

ToneParams GroupTone(const RenderFlags &o) {
    ToneParams t;
    if (!o.gamma.empty()) t.gamma = 1.0f / Components(o.gamma, "--gamma", 0.1f, 4.0f);
    if (!o.brightness.empty()) t.brightness = Components(o.brightness, "--brightness", 0.0f, 2.0f);
    if (!o.equalize.empty()) t.equalize = Components(o.equalize, "--equalize", 0.0f, 1.0f);
    return t;
}

}  // namespace

void AddRenderFlags(CLI::App *cmd, RenderFlags &o, bool withOutput) {
    if (withOutput)
        cmd->add_option("-o,--output", o.output,
                        "Output image: .png (8-bit, or --bits 16), .tif (float32, or --bits 16), "
                        ".exr (float32 RGBA + Z)")
            ->required();
    cmd->add_option("--channel", o.channel, "Render only this channel (0-based)");
    cmd->add_option("--frame", o.frame, "Time point (0-based)");
    cmd->add_option("--mode", o.mode, "dvr, mip or cmip (colour-mapped MIP)")
        ->check(CLI::IsMember({"dvr", "mip", "cmip"}));
    cmd->add_option("--size", o.size, "Image size WxH (default: 512 on the long side)");
    cmd->add_option("--view", o.view, "front, back, left, right, top or bottom")
        ->check(CLI::IsMember({"front", "back", "left", "right", "top", "bottom"}));
    cmd->add_option("--azimuth", o.azimuth, "Turn about the vertical axis, degrees");
    cmd->add_option("--elevation", o.elevation, "Tilt, degrees (+90 looks from the top)");
    cmd->add_option("--roll", o.roll, "Turn of the picture about the view direction, degrees");
    cmd->add_flag("--ortho", o.ortho, "Orthographic projection (the default)");
    cmd->add_option("--perspective", o.perspective,
                    "Perspective with this vertical field of "
                    "view in degrees");
    cmd->add_option("--zoom", o.zoom, "Zoom (1: the volume's x-y extent fills the image)");
    cmd->add_option("--interpolation", o.interpolation, "linear or nearest")
        ->check(CLI::IsMember({"linear", "nearest"}));
    cmd->add_option("--gamma3d", o.tf.gamma3d, "3D gamma (falloff), 0.1-4");
    cmd->add_option("--offset", o.tf.offset, "Offset (saturation) m");
    cmd->add_option("--boundary", o.tf.boundary, "Extract-boundary gradient threshold, 0-0.5");
    cmd->add_option("--low", o.tf.low, "Low threshold, 0-1");
    cmd->add_option("--auto-contrast", o.autoContrast,
                    "Fit each channel's low threshold and offset to its data: the PERCENT and "
                    "100-PERCENT percentiles (default 0.35, as Fiji's Auto); replaces --low "
                    "and --offset")
        ->expected(0, 1);
    cmd->add_option("--high", o.tf.high, "High threshold, 0-1");
    cmd->add_option("--softness", o.tf.softness, "Soft-threshold width w");
    cmd->add_option("--alpha", o.tf.alpha, "Alpha A, 0-1");
    cmd->add_flag("--transparent", o.tf.transparent, "Alpha power 2");
    cmd->add_flag("--invert", o.tf.invert, "Invert intensities");
    cmd->add_option("--luminance", o.tf.luminance, "Luminance L of the channel colour");
    cmd->add_option("--color", o.color, "Channel colour R,G,B in 0-1")->delimiter(',')->expected(3);
    cmd->add_option("--sample-rate", o.tf.sampleRate, "Samples per voxel along the ray, 0.1-5");
    cmd->add_flag("--shading", o.tf.shading, "Headlight shading inside DVR");
    cmd->add_option("--low-shading", o.tf.lowShading, "Low shading, 0-2");
    cmd->add_option("--high-shading", o.tf.highShading, "High shading (specular exponent), 0-10");
    cmd->add_option("--colormap", o.colormap, "Colour map for --mode cmip");
    cmd->add_option("--colormap-range", o.colormapRange, "LO,HI mapped to the colour map")
        ->delimiter(',')
        ->expected(2);
    cmd->add_option("--colormap-source", o.colormapSource, "intensity, x, y, z or gradient")
        ->check(CLI::IsMember({"intensity", "x", "y", "z", "gradient"}));
    cmd->add_flag("--colormap-inverse", o.colormapInverse, "Reverse the colour map");
    cmd->add_option("--channel-mode", o.channelMode,
                    "How channels combine: depth, layered or composite (the default)")
        ->check(CLI::IsMember({"depth", "layered", "composite"}));
    cmd->add_option("--channel-colors", o.channelColors,
                    "Default channel colours of a data file: file (the colours its header "
                    "states, the default) or spec (FluoRender's red, green, blue, white)")
        ->check(CLI::IsMember({"file", "spec"}));
    cmd->add_flag("--shading-overlay", o.shadingOverlay,
                  "MIP modes: multiply by a shaded white render (hue unchanged)");
    cmd->add_option("--shadow", o.shadow, "Shadow overlay with this intensity, 0-1");
    cmd->add_option("--mesh", o.meshes,
                    "Mesh (OBJ, PLY, STL) shown with the volume, FILE[:r,g,b[,alpha]]; repeatable")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--gamma", o.gamma, "2D gamma (UI units 0.1-4), G or R,G,B")->delimiter(',');
    cmd->add_option("--brightness", o.brightness,
                    "2D brightness B (the tone map's luminance), 0-2, B or R,G,B")
        ->delimiter(',');
    cmd->add_option("--equalize", o.equalize, "Scale-space equalization H, 0-1, H or R,G,B")
        ->delimiter(',');
    cmd->add_option("--background", o.background, "Background colour R,G,B in 0-1")
        ->delimiter(',')
        ->expected(3);
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)");
    cmd->add_option("--engine", o.engine,
                    "fast (default) or reference: the plain reference integrator, the same "
                    "image only slower")
        ->check(CLI::IsMember({"fast", "reference"}));
    cmd->add_option("--memory-mb", o.memoryMb,
                    "Memory budget in MiB: a volume larger than this is rendered brick by brick "
                    "from its file with at most this much of it in memory (default: half the "
                    "available memory; 0: always load whole; docs/out_of_core.md)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--bits", o.bits, "Output bits: 8 or 16 for PNG, 16 or 32 for TIFF")
        ->check(CLI::IsMember({8, 16, 32}));
}

void ParseSize(const std::string &text, int *w, int *h) {
    int a = 0, b = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
        throw Error("--size: expected WxH, got \"" + text + "\"");
    if (a < 1 || b < 1 || a > 16384 || b > 16384)
        throw Error("--size: each side must be 1 to 16384 pixels, got \"" + text + "\"");
    *w = a, *h = b;
}

CameraSettings MakeCameraSettings(const RenderFlags &o) {
    CameraSettings cs;
    auto given = [](double v) { return !std::isnan(v); };
    if (given(o.azimuth) || given(o.elevation) || given(o.roll))
        cs.angles =
            ViewAngles{given(o.azimuth) ? o.azimuth : 0.0, given(o.elevation) ? o.elevation : 0.0,
                       given(o.roll) ? o.roll : 0.0};
    else if (!NamedView(o.view.c_str(), &cs.angles))
        throw Error("--view: unknown view \"" + o.view + "\"");
    if (o.ortho && o.perspective > 0.0) throw Error("--ortho and --perspective exclude each other");
    if (o.perspective != 0.0) {
        if (!(o.perspective > 0.0 && o.perspective < 170.0))
            throw Error("--perspective: field of view must be in (0, 170) degrees");
        cs.projection = Projection::Perspective;
        cs.fovYDeg = o.perspective;
    }
    if (!(o.zoom > 0.0) || !std::isfinite(o.zoom)) throw Error("--zoom: must be positive");
    cs.zoom = o.zoom;
    return cs;
}

void ApplyChannelFlags(const RenderFlags &o, Channel *ch) {
    if (!ParseRenderMode(o.mode.c_str(), &ch->mode))
        throw Error("--mode: unknown \"" + o.mode + "\"");
    ch->interpolation =
        o.interpolation == "nearest" ? Interpolation::Nearest : Interpolation::Linear;
    if (!ParseColormapName(o.colormap, &ch->colormap.name))
        throw Error("--colormap: unknown \"" + o.colormap + "\"");
    ch->colormap.inverse = o.colormapInverse;
    if (!ParseColormapSource(o.colormapSource.c_str(), &ch->colormap.source))
        throw Error("--colormap-source: unknown \"" + o.colormapSource + "\"");
    if (o.colormapRange.size() == 2) {
        ch->colormap.low = o.colormapRange[0];
        ch->colormap.high = o.colormapRange[1];
        if (!(ch->colormap.high != ch->colormap.low))
            throw Error("--colormap-range: LO and HI must differ");
    }
}

MeshLayer ParseMeshOption(const std::string &text) {
    MeshLayer m;
    m.file = text;
    // FILE:r,g,b[,alpha]: the part after the last ':' when it is a list of numbers.
    size_t colon = text.rfind(':');
    if (colon != std::string::npos && colon + 1 < text.size() &&
        text.find_first_not_of("0123456789.,+-eE", colon + 1) == std::string::npos) {
        std::vector<float> v;
        size_t b = colon + 1;
        while (b <= text.size()) {
            size_t e = text.find(',', b);
            if (e == std::string::npos) e = text.size();
            std::string part = text.substr(b, e - b);
            char *end = nullptr;
            float x = std::strtof(part.c_str(), &end);
            if (part.empty() || *end != '\0' || !(x >= 0.0f && x <= 1.0f))
                throw Error("--mesh " + text + ": \"" + part + "\" is not a number in 0 to 1");
            v.push_back(x);
            b = e + 1;
        }
        if (v.size() != 3 && v.size() != 4)
            throw Error("--mesh " + text + ": give FILE:r,g,b or FILE:r,g,b,alpha");
        m.file = text.substr(0, colon);
        m.look.color = glm::vec3(v[0], v[1], v[2]);
        m.look.fileMaterials = false;
        if (v.size() == 4) m.look.alpha = v[3];
    }
    if (m.file.empty()) throw Error("--mesh: no file given");
    return m;
}

void CheckTransferFunction(const TransferFunction &tf) {
    auto range = [](const char *flag, float v, float lo, float hi) {
        if (!(v >= lo && v <= hi))
            throw Error(std::string(flag) + ": " + std::to_string(v) + " is outside " +
                        std::to_string(lo) + " to " + std::to_string(hi));
    };
    range("--gamma3d", tf.gamma3d, 0.01f, 10.0f);
    range("--offset", tf.offset, 1e-4f, 100.0f);
    range("--boundary", tf.boundary, 0.0f, 1.0f);
    range("--low", tf.low, 0.0f, 1.0f);
    range("--high", tf.high, 0.0f, 1.0f);
    range("--softness", tf.softness, 0.0f, 1.0f);
    range("--alpha", tf.alpha, 0.0f, 1.0f);
    range("--luminance", tf.luminance, 0.0f, 10.0f);
    range("--sample-rate", tf.sampleRate, 0.01f, 16.0f);
    range("--low-shading", tf.lowShading, 0.0f, 2.0f);
    range("--high-shading", tf.highShading, 0.0f, 100.0f);
    for (int i = 0; i < 3; ++i) range("--color", tf.color[i], 0.0f, 1.0f);
}

Scene SceneFromFlags(const std::vector<std::string> &files, const std::vector<DatasetInfo> &infos,
                     const RenderFlags &o) {
    CheckTransferFunction(o.tf);
    for (size_t f = 0; f < infos.size(); ++f) {
        if (o.frame < 0 || o.frame >= infos[f].frames)
            throw Error("--frame: " + std::to_string(o.frame) + " is outside 0 to " +
                        std::to_string(infos[f].frames - 1) + " (" + files[f] + ")");
        if (o.channel >= infos[f].channels || o.channel < -1)
            throw Error("--channel: " + std::to_string(o.channel) + " is outside 0 to " +
                        std::to_string(infos[f].channels - 1) + " (" + files[f] + ")");
    }
    ChannelColors colors = ChannelColors::File;
    if (!ParseChannelColors(o.channelColors, &colors))
        throw Error("--channel-colors: unknown \"" + o.channelColors + "\" (file or spec)");
    Scene scene = DefaultScene(files, infos, o.channel, colors);
    scene.frame = o.frame;
    scene.camera.settings = MakeCameraSettings(o);
    if (o.background.size() == 3)
        scene.background = {o.background[0], o.background[1], o.background[2]};
    Group &g = scene.layers.front();
    if (!ParseGroupMode(o.channelMode.c_str(), &g.mode))
        throw Error("--channel-mode: unknown \"" + o.channelMode + "\"");
    g.tone = GroupTone(o);
    for (Channel &ch : g.channels) {
        const glm::vec3 defaultColor = ch.tf.color;
        ch.tf = o.tf;
        ch.tf.color =
            o.color.size() == 3 ? glm::vec3(o.color[0], o.color[1], o.color[2]) : defaultColor;
        ApplyChannelFlags(o, &ch);
        ch.shadingOverlay = o.shadingOverlay;
        if (o.shadow >= 0.0f) {
            if (o.shadow > 1.0f) throw Error("--shadow: intensity must be 0 to 1");
            ch.shadow.enabled = true;
            ch.shadow.intensity = o.shadow;
        }
    }
    if (!o.size.empty()) ParseSize(o.size, &scene.width, &scene.height);
    return scene;
}

Scene SceneFromInput(const std::string &input, VolumeProvider &volumes, const RenderFlags &flags,
                     const CLI::App &cmd, std::vector<Keyframe> *keyframes) {
    if (InputKindOf(input) == InputKind::DataFile) {
        Scene scene = SceneFromFlags({input}, {volumes.Info(input)}, flags);
        ApplyAutoContrastFlag(scene, volumes, flags, cmd);
        return scene;
    }
    OpenedScene opened = OpenScene(input, volumes);  // not a data file: its own colours
    for (const std::string &w : opened.warnings)
        std::fprintf(stderr, "fluoray: warning: %s\n", w.c_str());
    // Explicit flags that make sense on a scene override it.
    if (cmd.count("--size")) ParseSize(flags.size, &opened.scene.width, &opened.scene.height);
    if (cmd.count("--frame")) opened.scene.frame = flags.frame;
    if (keyframes) *keyframes = std::move(opened.keyframes);
    ApplyAutoContrastFlag(opened.scene, volumes, flags, cmd);
    return opened.scene;
}

void ApplyAutoContrastFlag(Scene &scene, VolumeProvider &volumes, const RenderFlags &flags,
                           const CLI::App &cmd) {
    if (!cmd.count("--auto-contrast")) return;
    const double percent =
        flags.autoContrast.empty() ? kDefaultAutoContrastPercent : flags.autoContrast.front();
    if (!(percent >= 0.0 && percent < 50.0))
        throw Error("--auto-contrast: " + std::to_string(percent) + " is outside 0 to 50 percent");
    AutoContrast(scene, volumes, percent, RenderOptionsFromFlags(flags).memoryBudgetBytes);
}

RenderOptions RenderOptionsFromFlags(const RenderFlags &o) {
    RenderOptions options;
    if (!ParseEngine(o.engine, &options.engine))
        throw Error("--engine: unknown \"" + o.engine + "\"");
    options.memoryBudgetBytes =
        o.memoryMb >= 0.0 ? uint64_t(o.memoryMb * 1048576.0) : DefaultMemoryBudgetBytes();
    return options;
}

void CheckOutput(const RenderFlags &o) {
    if (!IsImageExtension(o.output))
        throw Error(o.output + ": unknown output type (use .png, .tif or .exr)");
    if (o.bits == 16 && std::filesystem::path(o.output).extension() == ".exr")
        throw Error("--bits 16: EXR output is always float32");
    if (!o.aov.empty() && std::filesystem::path(o.aov).extension() != ".exr")
        throw Error("--aov: " + o.aov + ": the stage images are written as EXR (.exr)");
}

void RenderAndWrite(const Scene &scene, VolumeProvider &volumes, const RenderFlags &o,
                    ChannelMarcher *marcher, bool write) {
    CheckOutput(o);
    SetThreadCount(o.threads);
    auto start = std::chrono::steady_clock::now();
    RenderOptions options = RenderOptionsFromFlags(o);
    options.marcher = marcher;
    StageCollector stages;
    if (!o.aov.empty()) options.stages = &stages;
    Image img = RenderScene(scene, volumes, options);
    if (!write) return;
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    WriteOptions wo;
    wo.bits = o.bits;
    WriteImage(o.output, img, wo);
    if (!o.aov.empty()) {
        WriteExrParts(o.aov, o.aov, stages.stages);
        std::printf("wrote %s (%zu stage images)\n", o.aov.c_str(), stages.stages.size());
    }
    size_t channels = 0;
    for (const Group &g : scene.layers) channels += g.channels.size();
    std::printf("wrote %s (%dx%d, %zu channel%s, %.0f ms on %d threads)\n", o.output.c_str(),
                img.width, img.height, channels, channels == 1 ? "" : "s", ms, ThreadCount());
}

}  // namespace fluoray::cli
