// fluoray render FILE -o OUT [options]
#include <chrono>
#include <cstdio>

#include "cli/command.h"
#include "cli/render_options.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/format.h"
#include "io/image_io.h"
#include "render/view_renderer.h"

namespace fluoray::cli {

ViewSetup MakeView(const Dataset &ds, const RenderOptions &o) {
    const DatasetInfo &info = ds.info;
    if (o.frame < 0 || o.frame >= info.frames)
        throw Error("--frame: " + std::to_string(o.frame) + " is outside 0 to " +
                    std::to_string(info.frames - 1) + " (" + info.path + ")");
    if (o.channel >= info.channels || o.channel < -1)
        throw Error("--channel: " + std::to_string(o.channel) + " is outside 0 to " +
                    std::to_string(info.channels - 1) + " (" + info.path + ")");
    CheckTransferFunction(o.tf);
    ViewSetup view;
    const Volume &first = ds.At(std::max(o.channel, 0), o.frame);
    int w, h;
    if (!o.size.empty()) {
        ParseSize(o.size, &w, &h);
    } else {
        // 512 on the long side, with the volume's physical x-y aspect ratio.
        glm::vec3 e = first.WorldBounds().Size();
        double aspect = double(e.x) / double(e.y);
        w = aspect >= 1.0 ? 512 : std::max(1, int(std::lround(512 * aspect)));
        h = aspect >= 1.0 ? std::max(1, int(std::lround(512 / aspect))) : 512;
    }
    view.camera = OrbitCamera(first.WorldBounds(), MakeCameraSettings(o), w, h);
    if (o.background.size() == 3)
        view.background = {o.background[0], o.background[1], o.background[2]};
    MarchSettings ms = MakeMarchSettings(o);
    int c0 = o.channel >= 0 ? o.channel : 0;
    int c1 = o.channel >= 0 ? o.channel + 1 : info.channels;
    for (int c = c0; c < c1; ++c) {
        ChannelSetup ch;
        ch.volume = &ds.At(c, o.frame);
        ch.tf = o.tf;
        ch.tf.color = o.color.size() == 3 ? glm::vec3(o.color[0], o.color[1], o.color[2])
                                          : DefaultChannelColor(c - c0, c1 - c0);
        ch.march = ms;
        ch.colormap = o.colormap;
        view.channels.push_back(ch);
    }
    return view;
}

void RenderAndWrite(const Dataset &ds, const RenderOptions &o) {
    if (!IsImageExtension(o.output))
        throw Error(o.output + ": unknown output type (use .png, .tif or .exr)");
    SetThreadCount(o.threads);
    ViewSetup view = MakeView(ds, o);
    auto start = std::chrono::steady_clock::now();
    Image img = RenderView(view);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    WriteOptions wo;
    wo.bits = o.bits;
    WriteImage(o.output, img, wo);
    std::printf("wrote %s (%dx%d, %zu channel%s, %s, %.0f ms on %d threads)\n", o.output.c_str(),
                img.width, img.height, view.channels.size(), view.channels.size() == 1 ? "" : "s",
                o.mode.c_str(), ms, ThreadCount());
}

void AddRenderCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderOptions>();
    auto input = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand("render", "Render a data file to an image");
    cmd->add_option("FILE", *input, "Data file (TIFF stack, ImageJ hyperstack, ...)")->required();
    AddRenderOptions(cmd, *opt);
    cmd->callback([opt, input] {
        Dataset ds = ReadDataset(*input);
        RenderAndWrite(ds, *opt);
    });
}

}  // namespace fluoray::cli
