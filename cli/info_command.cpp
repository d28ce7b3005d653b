// fluoray info FILE [--json]
#include <cstdio>

#include <nlohmann/json.hpp>

#include "api/dataset_json.h"
#include "cli/command.h"
#include "cli/read_flags.h"
#include "io/format.h"

namespace fluoray::cli {

namespace {

void PrintText(const nlohmann::json &j) {
    std::printf("file:      %s\n", j["path"].get<std::string>().c_str());
    std::printf("format:    %s\n", j["format"].get<std::string>().c_str());
    std::printf("size:      %d x %d x %d voxels\n", j["size"]["x"].get<int>(),
                j["size"]["y"].get<int>(), j["size"]["z"].get<int>());
    std::printf("channels:  %d\n", j["channels"].get<int>());
    std::printf("frames:    %d\n", j["frames"].get<int>());
    std::printf("dtype:     %s (%d bits used)\n", j["dtype"].get<std::string>().c_str(),
                j["bits"].get<int>());
    std::printf("spacing:   %g x %g x %g %s%s\n", j["spacing"]["x"].get<double>(),
                j["spacing"]["y"].get<double>(), j["spacing"]["z"].get<double>(),
                j["unit"].get<std::string>().c_str(),
                j["spacing_from_file"].get<bool>() ? "" : " (not in the file: defaults)");
    const auto &ci = j["channel_info"];
    for (size_t c = 0; c < j["range"].size(); ++c) {
        std::string name = c < ci.size() ? ci[c]["name"].get<std::string>() : "";
        std::printf("channel %zu: range [%g, %g]%s%s\n", c, j["range"][c][0].get<double>(),
                    j["range"][c][1].get<double>(), name.empty() ? "" : "  ", name.c_str());
    }
    for (const auto &[k, v] : j["metadata"].items())
        std::printf("%s: %s\n", k.c_str(), v.get<std::string>().c_str());
}

}  // namespace

void AddInfoCommand(CLI::App &app) {
    auto input = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    auto noSeries = std::make_shared<bool>(false);
    auto read = std::make_shared<ReadFlags>();
    CLI::App *cmd = app.add_subcommand("info",
                                       "Describe a data file: format, size, channels, "
                                       "time points, type, spacing, value ranges");
    cmd->add_option("FILE", *input, "Data file")->required();
    cmd->add_flag("--json", *json, "Print one JSON object");
    cmd->add_flag("--no-series", *noSeries, "Describe this file alone, not its time series");
    AddReadFlags(cmd, *read);
    cmd->callback([input, json, noSeries, read] {
        ReadOptions ro = ReadOptionsFromFlags(*read);
        ro.series = !*noSeries;
        Dataset ds = ReadDataset(*input, ro);
        nlohmann::json j = DatasetInfoJson(ds);
        if (*json)
            std::printf("%s\n", j.dump(2).c_str());
        else
            PrintText(j);
    });
}

}  // namespace fluoray::cli
