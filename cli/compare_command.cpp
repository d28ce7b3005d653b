// fluoray compare RENDER REFERENCE [--diff OUT.png] [--json]: SSIM, PSNR, normalised RMS
// error and the 99th-percentile difference, on the whole image and on the lit region
// (render/compare.h states the definitions).
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "io/image_io.h"
#include "render/compare.h"

namespace fluoray::cli {

namespace {

nlohmann::json MetricsJson(const ImageMetrics &m) {
    auto finite = [](double v) -> nlohmann::json {
        if (std::isfinite(v)) return v;
        return nullptr;  // JSON has no infinity: null means "identical" for PSNR
    };
    return {{"ssim", m.ssim},
            {"ssim_rgb", m.ssimRgb},
            {"psnr", finite(m.psnr)},
            {"nrmse", finite(m.nrmse)},
            {"p99", m.p99}};
}

void PrintMetrics(const char *what, const ImageMetrics &m) {
    std::printf("%-6s SSIM %.4f (RGB %.4f)  PSNR %.2f dB  NRMSE %.4f  p99 %.0f\n", what, m.ssim,
                m.ssimRgb, m.psnr, m.nrmse, m.p99);
}

}  // namespace

void AddCompareCommand(CLI::App &app) {
    auto render = std::make_shared<std::string>();
    auto reference = std::make_shared<std::string>();
    auto diff = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App *cmd =
        app.add_subcommand("compare",
                           "Compare a render with a reference image: SSIM, PSNR, NRMSE and p99 "
                           "difference, whole and on the lit region (8-bit values)");
    cmd->add_option("RENDER", *render, "The image under test (.png, .tif, .exr)")->required();
    cmd->add_option("REFERENCE", *reference, "The reference image, same size")->required();
    cmd->add_option("--diff", *diff,
                    "Write a difference image: red where RENDER is brighter, green where "
                    "REFERENCE is (x4), blue a quarter of REFERENCE");
    cmd->add_flag("--json", *json, "Print the figures as JSON");
    cmd->callback([=] {
        Image a = ReadImage(*render), b = ReadImage(*reference);
        Comparison c = CompareImages(a, b);
        if (!diff->empty()) WriteImage(*diff, DifferenceImage(a, b));
        const ROI &r = c.litRegion;
        if (*json) {
            nlohmann::json j = {{"render", *render},
                                {"reference", *reference},
                                {"size", {a.width, a.height}},
                                {"whole", MetricsJson(c.whole)},
                                {"lit", MetricsJson(c.lit)}};
            if (r.All())
                j["lit_region"] = nullptr;
            else
                j["lit_region"] = {{"x0", r.x0}, {"x1", r.x1}, {"y0", r.y0}, {"y1", r.y1}};
            std::printf("%s\n", j.dump(2).c_str());
            return;
        }
        PrintMetrics("whole", c.whole);
        if (r.All()) {
            std::printf("lit    (no pixel is lit: same as whole)\n");
        } else {
            PrintMetrics("lit", c.lit);
            std::printf("lit region x %d-%d, y %d-%d (%dx%d)\n", r.x0, r.x1, r.y0, r.y1, r.Width(),
                        r.Height());
        }
    });
}

}  // namespace fluoray::cli
