// fluoray tonemap IN -o OUT [--gamma G] [--luminance L] [--equalize H]
// Applies the 2D tone map of spec section 4 to a float image (EXR or float TIFF) and
// writes the result as float: premultiplied colour in, premultiplied colour out, alpha
// and depth unchanged.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <memory>
#include <string>

#include "cli/command.h"
#include "core/error.h"
#include "core/text.h"
#include "imagespace/tone_map.h"
#include "io/image_io.h"

namespace fluoray::cli {

namespace {

struct TonemapOptions {
    std::string input, output;
    std::string gamma = "1", luminance = "1", equalize = "0";
};

// EXR or TIFF by extension (the formats that keep float colour).
bool IsFloatImagePath(const std::string &path) {
    const std::string p = Lower(path);
    auto ends = [&](const std::string &e) {
        return p.size() >= e.size() && p.compare(p.size() - e.size(), e.size(), e) == 0;
    };
    return ends(".exr") || ends(".tif") || ends(".tiff");
}

// "v" or "r,g,b"; each value within [lo, hi] (hi excluded when hiOpen). Errors name the flag.
glm::vec3 ParseComponents(const std::string &flag, const std::string &text, float lo, float hi,
                          bool hiOpen) {
    glm::vec3 v(0.0f);
    int n = 0;
    size_t start = 0;
    while (true) {
        size_t comma = text.find(',', start);
        std::string item =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        if (n >= 3) throw Error(flag + ": expected one value or three (r,g,b), got '" + text + "'");
        char *end = nullptr;
        const float x = std::strtof(item.c_str(), &end);
        if (item.empty() || end == item.c_str() || *end != '\0' || !(x == x))
            throw Error(flag + ": '" + item + "' is not a number");
        const bool above = hiOpen ? !(x < hi) : !(x <= hi);
        if (x < lo || above)
            throw Error(flag + ": " + item + " is outside [" + std::to_string(lo).substr(0, 3) +
                        ", " + std::to_string(hi).substr(0, 3) + (hiOpen ? ")" : "]"));
        v[n++] = x;
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (n == 1) return glm::vec3(v[0]);
    if (n != 3) throw Error(flag + ": expected one value or three (r,g,b), got '" + text + "'");
    return v;
}

void RunTonemap(const TonemapOptions &o) {
    // Parameters first, so a bad flag is reported before any file is touched.
    const glm::vec3 gammaUi = ParseComponents("--gamma", o.gamma, 0.1f, 4.0f, false);
    const glm::vec3 luminance = ParseComponents("--luminance", o.luminance, 0.0f, 2.0f, true);
    const glm::vec3 equalize = ParseComponents("--equalize", o.equalize, 0.0f, 1.0f, false);
    if (!IsFloatImagePath(o.input))
        throw FileError(o.input, "not an EXR or TIFF image (expected .exr, .tif or .tiff)");
    if (!IsFloatImagePath(o.output))
        throw FileError(o.output, "output must be EXR or TIFF (.exr, .tif or .tiff) to keep float");

    // Γ = 1/gamma_UI; --luminance is B of spec section 4 step 2 directly.
    const ToneParams params(1.0f / gammaUi, luminance, equalize);
    const Image in = ReadImage(o.input);  // throws naming the file
    Image out;
    if (!ToneMap(out, in, params)) throw FileError(o.input, "malformed image");
    WriteOptions w;
    w.bits = 32;
    WriteImage(o.output, out, w);
}

}  // namespace

void AddTonemapCommand(CLI::App &app) {
    auto o = std::make_shared<TonemapOptions>();
    CLI::App *cmd = app.add_subcommand(
        "tonemap",
        "Tone-map a float image (spec section 4): gamma, luminance and scale-space "
        "equalization, on premultiplied colour; alpha and depth pass through");
    cmd->add_option("IN", o->input, "input image, EXR or float TIFF")->required();
    cmd->add_option("-o,--output", o->output, "output image, EXR or float TIFF")->required();
    cmd->add_option("--gamma", o->gamma,
                    "gamma as FluoRender shows it, 0.1-4, applied as the exponent 1/G; "
                    "one value or r,g,b (e.g. 1.2,1.0,0.8)")
        ->default_str("1");
    cmd->add_option("--luminance", o->luminance,
                    "brightness B in [0, 2) before the remap f(B) (1 = unchanged, 2 and "
                    "above would be f = 256); one value or r,g,b")
        ->default_str("1");
    cmd->add_option("--equalize", o->equalize,
                    "equalization blend H in [0, 1] (0 = off); one value or r,g,b")
        ->default_str("0");
    cmd->callback([o]() { RunTonemap(*o); });
}

}  // namespace fluoray::cli
