// The options shared by every command that renders (render, demo, movie): camera,
// mode, transfer function, output. Flags carry the spec's parameter names.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/camera.h"
#include "core/dataset.h"
#include "core/scene.h"
#include "core/transfer_function.h"
#include "io/keyframes.h"
#include "render/render_options.h"
#include "render/scene_renderer.h"
#include "render/stage_sink.h"

namespace fluoray::cli {

struct RenderFlags {
    std::string output;
    int channel = -1;  // -1: all channels
    int frame = 0;
    std::string mode = "dvr";
    std::string size;  // "WxH"; empty: 512 on the long side, the volume's aspect
    std::string view = "front";
    // NaN = not given; any given angle replaces --view.
    double azimuth = std::nan(""), elevation = std::nan(""), roll = std::nan("");
    double perspective = 0.0;  // field of view in degrees; 0 = orthographic
    bool ortho = false;
    double zoom = 1.0;
    std::string interpolation = "linear";
    std::string engine = "fast";    // or "reference" (render/render_options.h)
    std::vector<float> color;       // R,G,B
    std::vector<float> background;  // R,G,B
    int threads = 0;
    // Out-of-core budget in MiB (RenderOptions::memoryBudgetBytes); < 0: the default
    // (DefaultMemoryBudgetBytes), 0: none.
    double memoryMb = -1.0;
    int bits = 0;
    // Transfer function, by spec names; defaults are the spec's shipped defaults.
    TransferFunction tf;
    // Colour-mapped MIP.
    std::string colormap = "rainbow";
    std::vector<float> colormapRange;  // LO,HI
    std::string colormapSource = "intensity";
    bool colormapInverse = false;
    // Multi-channel and image-space options.
    std::string channelMode = "composite";  // the default group's mode
    std::string channelColors = "file";     // api/default_scene.h ChannelColors
    bool shadingOverlay = false;
    float shadow = -1.0f;                            // shadow intensity; < 0 = off
    std::vector<float> gamma, brightness, equalize;  // group tone, UI units; 1 or 3 values
    std::vector<std::string> meshes;                 // --mesh FILE[:r,g,b[,alpha]], repeatable
    // --auto-contrast [PERCENT] (api/auto_contrast.h); empty when given without a value.
    std::vector<double> autoContrast;
    // --aov FILE.exr (render only): the frame's stage images as a multi-part EXR.
    std::string aov;
};

// Registers the options on a subcommand. `withOutput`: adds -o/--output (required).
void AddRenderFlags(CLI::App *cmd, RenderFlags &opt, bool withOutput = true);

// Validated pieces; each throws fluoray::Error naming the flag on a bad value.
void ParseSize(const std::string &text, int *width, int *height);
CameraSettings MakeCameraSettings(const RenderFlags &opt);
// --mode, --interpolation and the colour-map flags applied to a channel.
void ApplyChannelFlags(const RenderFlags &opt, Channel *channel);
void CheckTransferFunction(const TransferFunction &tf);
// --mesh FILE[:r,g,b[,alpha]] as a scene mesh layer (colour replaces the file's materials;
// alpha defaults to FluoRender's 0.7).
MeshLayer ParseMeshOption(const std::string &text);

// The scene a data file's flags describe: DefaultScene (api/default_scene.h) with every
// given flag applied (camera, mode, transfer function, colours, group mode and tone,
// overlays, size). `infos[i]` describes `files[i]`. Errors name the flag.
Scene SceneFromFlags(const std::vector<std::string> &files, const std::vector<DatasetInfo> &infos,
                     const RenderFlags &flags);

// The render options the flags choose (--engine, --memory-mb).
RenderOptions RenderOptionsFromFlags(const RenderFlags &flags);

// The scene of a render or movie input: a data file's SceneFromFlags, or a scene file's
// or project's scene (api/open_scene.h) with --size and --frame applied when given on
// `cmd`. A scene file's key frames go to *keyframes when not null.
Scene SceneFromInput(const std::string &input, VolumeProvider &volumes, const RenderFlags &flags,
                     const CLI::App &cmd, std::vector<Keyframe> *keyframes);

// --auto-contrast [PERCENT] when given on `cmd`: every channel's low threshold and offset
// fitted to its data (api/auto_contrast.h), replacing --low and --offset.
void ApplyAutoContrastFlag(Scene &scene, VolumeProvider &volumes, const RenderFlags &flags,
                           const CLI::App &cmd);

// Checks -o's type against --bits.
void CheckOutput(const RenderFlags &flags);

// Renders and writes flags.output (and flags.aov's stage images when given); prints one
// line saying what was written. `marcher`: where the marches run (RenderOptions::marcher);
// `write` false: render only (the ranks of an MPI job other than rank 0).
void RenderAndWrite(const Scene &scene, VolumeProvider &volumes, const RenderFlags &flags,
                    ChannelMarcher *marcher = nullptr, bool write = true);

}  // namespace fluoray::cli
