// fluoray render FILE -o OUT [options]: FILE is a data file, a scene file (.json) or a
// FluoRender project (.vrp).
#include <cstdio>

#include "api/dataset_provider.h"
#include "cli/command.h"
#include "cli/read_flags.h"
#include "cli/render_flags.h"

namespace fluoray::cli {

void AddRenderCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderFlags>();
    auto input = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand(
        "render",
        "Render a data file (all channels, FluoRender's defaults) or a scene file (.json)");
    cmd->add_option("FILE", *input, "Data file (TIFF, ImageJ hyperstack, ...) or scene .json")
        ->required();
    auto read = std::make_shared<ReadFlags>();
    AddRenderFlags(cmd, *opt);
    AddReadFlags(cmd, *read);
    cmd->callback([opt, input, cmd, read] {
        DatasetProvider provider(ReadOptionsFromFlags(*read));
        Scene scene = SceneFromInput(*input, provider, *opt, *cmd, nullptr);
        for (const std::string &m : opt->meshes) scene.meshes.push_back(ParseMeshOption(m));
        RenderAndWrite(scene, provider, *opt);
    });
}

}  // namespace fluoray::cli
