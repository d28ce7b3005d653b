// fluoray info FILE [--json]
#include <algorithm>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/dataset_json.h"
#include "cli/command.h"
#include "cli/read_flags.h"
#include "core/text.h"
#include "io/format.h"
#include "io/multiscale.h"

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
    if (j.contains("levels")) {
        const int shown = j["level"].get<int>();
        for (size_t l = 0; l < j["levels"].size(); ++l) {
            const auto &lv = j["levels"][l];
            std::printf("level %zu:   %d x %d x %d voxels of %g x %g x %g %s, chunks %d x %d x %d%s\n", l,
                        lv["size"]["x"].get<int>(), lv["size"]["y"].get<int>(),
                        lv["size"]["z"].get<int>(), lv["spacing"]["x"].get<double>(),
                        lv["spacing"]["y"].get<double>(), lv["spacing"]["z"].get<double>(),
                        j["unit"].get<std::string>().c_str(), lv["chunk"]["x"].get<int>(),
                        lv["chunk"]["y"].get<int>(), lv["chunk"]["z"].get<int>(),
                        int(l) == shown ? "  (ranges read here)" : "");
        }
    }
    // Keys in natural order, so "series 2" comes before "series 10".
    std::vector<std::pair<std::string, std::string>> meta;
    for (const auto &[k, v] : j["metadata"].items()) meta.emplace_back(k, v.get<std::string>());
    std::stable_sort(meta.begin(), meta.end(),
                     [](const auto &a, const auto &b) { return NaturalLess(a.first, b.first); });
    for (const auto &[k, v] : meta) std::printf("%s: %s\n", k.c_str(), v.c_str());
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
        // Multiresolution files: sizes and spacing of level 0, value ranges read from the
        // coarsest level (or from --level), so that describing a file larger than memory
        // reads a small part of it.
        const bool multiscale = IsMultiscalePath(*input);
        if (multiscale && ro.level < 0) ro.level = OpenMultiscale(*input, ro)->Levels() - 1;
        Dataset ds = ReadDataset(*input, ro);
        if (multiscale) {
            ds.info.size = ds.info.levels.at(0).size;
            ds.info.spacing = ds.info.levels.at(0).spacing;
        }
        nlohmann::json j = DatasetInfoJson(ds);
        if (*json)
            std::printf("%s\n", j.dump(2).c_str());
        else
            PrintText(j);
    });
}

}  // namespace fluoray::cli
