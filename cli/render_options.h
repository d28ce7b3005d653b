// The options shared by every command that renders (render, demo, movie): camera,
// mode, transfer function, output. Flags carry the spec's parameter names.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/camera.h"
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
};

// Registers the options on a subcommand. `withOutput`: adds -o/--output (required).
void AddRenderOptions(CLI::App *cmd, RenderOptions &opt, bool withOutput = true);

// Validated pieces; each throws fluoray::Error naming the flag on a bad value.
void ParseSize(const std::string &text, int *width, int *height);
CameraSettings MakeCameraSettings(const RenderOptions &opt);
MarchSettings MakeMarchSettings(const RenderOptions &opt);
void CheckTransferFunction(const TransferFunction &tf);

}  // namespace fluoray::cli

namespace fluoray {
struct Dataset;
struct ViewSetup;
}  // namespace fluoray

namespace fluoray::cli {
// The view the options describe for a loaded dataset (all channels, or --channel).
ViewSetup MakeView(const Dataset &dataset, const RenderOptions &opt);
// Renders and writes opt.output; prints one line saying what was written.
void RenderAndWrite(const Dataset &dataset, const RenderOptions &opt);
}  // namespace fluoray::cli
