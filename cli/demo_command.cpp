// fluoray demo [-o FILE]: renders the built-in phantom (no data file needed).
#include <cstdio>

#include "api/dataset_provider.h"
#include "cli/command.h"
#include "cli/render_flags.h"
#include "core/phantom.h"

namespace fluoray::cli {

void AddDemoCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderFlags>();
    opt->output = "fluoray-demo.png";
    opt->size = "768x768";
    opt->azimuth = 25.0;
    opt->elevation = 20.0;
    opt->perspective = 30.0;
    opt->zoom = 0.75;
    CLI::App *cmd = app.add_subcommand(
        "demo",
        "Render the built-in confocal-like phantom: nuclei, filaments and spots in three "
        "channels, fading with depth, with noise");
    cmd->add_option("-o,--output", opt->output, "Output image (.png, .tif, .exr)");
    AddRenderFlags(cmd, *opt, /*withOutput=*/false);
    cmd->callback([opt] {
        const std::string name = "(phantom)";
        DatasetProvider provider;
        provider.Add(name, MakePhantom(PhantomSettings{}));
        Scene scene = SceneFromFlags({name}, {provider.Info(name)}, *opt);
        RenderAndWrite(scene, provider, *opt);
    });
}

}  // namespace fluoray::cli
