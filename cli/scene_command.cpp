// fluoray scene FILE... : prints the default scene for data files, as JSON.
#include <cstdio>

#include "api/dataset_provider.h"
#include "cli/command.h"
#include "cli/read_flags.h"
#include "cli/render_flags.h"
#include "io/scene_file.h"
#include "io/vrp.h"

namespace fluoray::cli {

void AddSceneCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderFlags>();
    auto inputs = std::make_shared<std::vector<std::string>>();
    CLI::App *cmd = app.add_subcommand(
        "scene",
        "Print the default scene for one or more data files as JSON (a starting point "
        "for `fluoray render scene.json`)");
    cmd->add_option("FILE", *inputs, "Data files, or one FluoRender project (.vrp)")->required();
    auto read = std::make_shared<ReadFlags>();
    AddRenderFlags(cmd, *opt, /*withOutput=*/false);
    AddReadFlags(cmd, *read);
    cmd->callback([opt, inputs, cmd, read] {
        if (inputs->size() == 1 && IsProjectFile(inputs->front())) {
            // A FluoRender project: its equivalent scene.
            std::fputs(SceneToJson(ReadProject(inputs->front())).c_str(), stdout);
            return;
        }
        DatasetProvider provider(ReadOptionsFromFlags(*read));
        std::vector<DatasetInfo> infos;
        for (const std::string &f : *inputs) infos.push_back(provider.Info(f));
        Scene scene = SceneFromFlags(*inputs, infos, *opt);
        ApplyAutoContrastFlag(scene, provider, *opt, *cmd);
        std::fputs(SceneToJson(scene).c_str(), stdout);
    });
}

}  // namespace fluoray::cli
