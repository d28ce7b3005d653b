// The options shared by every command that renders (render, demo, movie): camera,
// mode, transfer function, output. Flags carry the spec's parameter names.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/camera.h"
#include "core/scene.h"
#include "core/transfer_function.h"
#include "raymarch/march_settings.h"

namespace fluoray::cli {

struct RenderOptions {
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
    std::string engine = "fast";    // or "reference" (Scene::referenceEngine)
    std::vector<float> color;       // R,G,B
    std::vector<float> background;  // R,G,B
    int threads = 0;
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
    bool shadingOverlay = false;
    float shadow = -1.0f;                            // shadow intensity; < 0 = off
    std::vector<float> gamma, brightness, equalize;  // group tone, UI units; 1 or 3 values
    std::vector<std::string> meshes;                 // --mesh FILE[:r,g,b[,alpha]], repeatable
};

// Registers the options on a subcommand. `withOutput`: adds -o/--output (required).
void AddRenderOptions(CLI::App *cmd, RenderOptions &opt, bool withOutput = true);

// Validated pieces; each throws fluoray::Error naming the flag on a bad value.
void ParseSize(const std::string &text, int *width, int *height);
CameraSettings MakeCameraSettings(const RenderOptions &opt);
MarchSettings MakeMarchSettings(const RenderOptions &opt);
void CheckTransferFunction(const TransferFunction &tf);
// --mesh FILE[:r,g,b[,alpha]] as a scene mesh layer (colour replaces the file's materials;
// alpha defaults to FluoRender's 0.7).
MeshLayer ParseMeshOption(const std::string &text);

}  // namespace fluoray::cli

#include "core/scene.h"
#include "render/scene_renderer.h"

namespace fluoray {
struct Dataset;
}

namespace fluoray::cli {

// The default scene FluoRender builds for data files (spec section 6-7): all channels in
// one composite group (or --channel alone), red/green/blue/white, the options applied.
Scene SceneFromOptions(const std::vector<std::string> &files,
                       const std::vector<const Dataset *> &datasets, const RenderOptions &opt);

// Applies command-line overrides that make sense on a loaded scene file (size, threads,
// view, background) when given explicitly.
void CheckOutput(const RenderOptions &opt);

// Renders and writes opt.output; prints one line saying what was written.
void RenderAndWrite(const Scene &scene, VolumeProvider &volumes, const RenderOptions &opt);

}  // namespace fluoray::cli
