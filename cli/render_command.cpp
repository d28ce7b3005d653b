// fluoray render FILE -o OUT [options]: FILE is a data file, a scene file (.json) or a
// FluoRender project (.vrp).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli/command.h"
#include "cli/dataset_provider.h"
#include "cli/render_options.h"
#include "core/error.h"
#include "core/parallel.h"
#include "io/format.h"
#include "io/image_io.h"
#include "io/scene_file.h"
#include "io/vrp.h"

namespace fluoray::cli {

namespace {

bool IsSceneFile(const std::string &path) {
    std::string ext = std::filesystem::path(path).extension().string();
    return ext == ".json" || ext == ".JSON";
}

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

ToneParams GroupTone(const RenderOptions &o) {
    ToneParams t;
    if (!o.gamma.empty()) t.gamma = 1.0f / Components(o.gamma, "--gamma", 0.1f, 4.0f);
    if (!o.brightness.empty()) t.brightness = Components(o.brightness, "--brightness", 0.0f, 2.0f);
    if (!o.equalize.empty()) t.equalize = Components(o.equalize, "--equalize", 0.0f, 1.0f);
    return t;
}

}  // namespace

Scene SceneFromOptions(const std::vector<std::string> &files,
                       const std::vector<const Dataset *> &datasets, const RenderOptions &o) {
    CheckTransferFunction(o.tf);
    Scene scene;
    scene.frame = o.frame;
    scene.camera.settings = MakeCameraSettings(o);
    if (o.background.size() == 3)
        scene.background = {o.background[0], o.background[1], o.background[2]};
    MarchSettings ms = MakeMarchSettings(o);

    Group g;
    if (!ParseGroupMode(o.channelMode.c_str(), &g.mode))
        throw Error("--channel-mode: unknown \"" + o.channelMode + "\"");
    g.tone = GroupTone(o);
    g.name = "default";
    std::vector<std::pair<size_t, int>> picks;  // (file index, channel)
    for (size_t f = 0; f < datasets.size(); ++f) {
        const DatasetInfo &info = datasets[f]->info;
        if (o.frame < 0 || o.frame >= info.frames)
            throw Error("--frame: " + std::to_string(o.frame) + " is outside 0 to " +
                        std::to_string(info.frames - 1) + " (" + files[f] + ")");
        if (o.channel >= info.channels || o.channel < -1)
            throw Error("--channel: " + std::to_string(o.channel) + " is outside 0 to " +
                        std::to_string(info.channels - 1) + " (" + files[f] + ")");
        if (o.channel >= 0)
            picks.push_back({f, o.channel});
        else
            for (int c = 0; c < info.channels; ++c) picks.push_back({f, c});
    }
    ColormapName cmap;
    if (!ParseColormapName(o.colormap, &cmap))
        throw Error("--colormap: unknown \"" + o.colormap + "\"");
    for (size_t i = 0; i < picks.size(); ++i) {
        const auto [f, c] = picks[i];
        Channel ch;
        const DatasetInfo &info = datasets[f]->info;
        ch.name = c < int(info.channelInfo.size()) && !info.channelInfo[c].name.empty()
                      ? info.channelInfo[c].name
                      : "channel " + std::to_string(c);
        ch.source = VolumeRef{files[f], c, -1};
        ch.tf = o.tf;
        ch.tf.color = o.color.size() == 3 ? glm::vec3(o.color[0], o.color[1], o.color[2])
                                          : DefaultChannelColor(int(i), int(picks.size()));
        ch.mode = ms.mode;
        ch.interpolation = ms.interpolation;
        ch.colormap.name = cmap;
        ch.colormap.inverse = o.colormapInverse;
        ch.colormap.low = ms.colormapLow;
        ch.colormap.high = ms.colormapHigh;
        ch.colormap.source = ms.colormapSource;
        ch.shadingOverlay = o.shadingOverlay;
        if (o.shadow >= 0.0f) {
            if (o.shadow > 1.0f) throw Error("--shadow: intensity must be 0 to 1");
            ch.shadow.enabled = true;
            ch.shadow.intensity = o.shadow;
        }
        g.channels.push_back(ch);
    }
    scene.layers.push_back(g);

    // Size: --size, else 512 on the long side with the first volume's x-y aspect.
    if (!o.size.empty()) {
        ParseSize(o.size, &scene.width, &scene.height);
    } else {
        const DatasetInfo &info = datasets[0]->info;
        double aspect = (info.size.x * info.spacing.x) / (info.size.y * info.spacing.y);
        scene.width = aspect >= 1.0 ? 512 : std::max(1, int(std::lround(512 * aspect)));
        scene.height = aspect >= 1.0 ? std::max(1, int(std::lround(512 / aspect))) : 512;
    }
    return scene;
}

void CheckOutput(const RenderOptions &o) {
    if (!IsImageExtension(o.output))
        throw Error(o.output + ": unknown output type (use .png, .tif or .exr)");
    if (o.bits == 16 && std::filesystem::path(o.output).extension() == ".exr")
        throw Error("--bits 16: EXR output is always float32");
}

void RenderAndWrite(const Scene &scene, VolumeProvider &volumes, const RenderOptions &o) {
    CheckOutput(o);
    SetThreadCount(o.threads);
    auto start = std::chrono::steady_clock::now();
    Scene chosen = scene;
    chosen.referenceEngine = o.engine == "reference";
    Image img = RenderScene(chosen, volumes);
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    WriteOptions wo;
    wo.bits = o.bits;
    WriteImage(o.output, img, wo);
    size_t channels = 0;
    for (const Group &g : scene.layers) channels += g.channels.size();
    std::printf("wrote %s (%dx%d, %zu channel%s, %.0f ms on %d threads)\n", o.output.c_str(),
                img.width, img.height, channels, channels == 1 ? "" : "s", ms, ThreadCount());
}

void AddRenderCommand(CLI::App &app) {
    auto opt = std::make_shared<RenderOptions>();
    auto input = std::make_shared<std::string>();
    CLI::App *cmd = app.add_subcommand(
        "render",
        "Render a data file (all channels, FluoRender's defaults) or a scene file (.json)");
    cmd->add_option("FILE", *input, "Data file (TIFF, ImageJ hyperstack, ...) or scene .json")
        ->required();
    AddRenderOptions(cmd, *opt);
    cmd->callback([opt, input, cmd] {
        DatasetProvider provider;
        Scene scene;
        if (IsSceneFile(*input) || IsProjectFile(*input)) {
            scene = IsProjectFile(*input) ? ReadProject(*input) : ReadSceneFile(*input);
            // Explicit flags that make sense on a scene override it.
            if (cmd->count("--size")) ParseSize(opt->size, &scene.width, &scene.height);
            if (cmd->count("--frame")) scene.frame = opt->frame;
        } else {
            const Dataset &ds = provider.Load(*input);
            scene = SceneFromOptions({*input}, {&ds}, *opt);
        }
        for (const std::string &m : opt->meshes) scene.meshes.push_back(ParseMeshOption(m));
        RenderAndWrite(scene, provider, *opt);
    });
}

}  // namespace fluoray::cli
