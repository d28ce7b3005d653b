// fluoray info FILE [--json]
#include <cstdio>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "io/format.h"

namespace fluoray::cli {

namespace {

nlohmann::json InfoJson(const Dataset &ds) {
    const DatasetInfo &in = ds.info;
    nlohmann::json j;
    j["path"] = in.path;
    j["format"] = in.format;
    j["size"] = {{"x", in.size.x}, {"y", in.size.y}, {"z", in.size.z}};
    j["channels"] = in.channels;
    j["frames"] = in.frames;
    j["dtype"] = VoxelTypeName(in.type);
    j["bits"] = in.bitsUsed > 0 ? in.bitsUsed : int(8 * VoxelBytes(in.type));
    j["spacing"] = {{"x", in.spacing.x}, {"y", in.spacing.y}, {"z", in.spacing.z}};
    j["spacing_from_file"] = in.spacingFromFile;
    j["unit"] = in.unit;
    nlohmann::json range = nlohmann::json::array();
    for (int c = 0; c < in.channels; ++c) {
        float lo = 0, hi = 0;
        for (int t = 0; t < in.frames; ++t) {
            const Volume &v = ds.At(c, t);
            lo = t == 0 ? v.dataMin : std::min(lo, v.dataMin);
            hi = t == 0 ? v.dataMax : std::max(hi, v.dataMax);
        }
        range.push_back({lo, hi});
    }
    j["range"] = range;
    nlohmann::json chans = nlohmann::json::array();
    for (const ChannelInfo &c : in.channelInfo) {
        nlohmann::json cj = {{"name", c.name}};
        if (c.emissionNm > 0) cj["emission_nm"] = c.emissionNm;
        if (c.excitationNm > 0) cj["excitation_nm"] = c.excitationNm;
        if (c.hasColor) cj["color"] = {c.color.r, c.color.g, c.color.b};
        chans.push_back(cj);
    }
    j["channel_info"] = chans;
    nlohmann::json extra = nlohmann::json::object();
    for (const auto &[k, v] : in.extra) extra[k] = v;
    j["metadata"] = extra;
    return j;
}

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
    CLI::App *cmd = app.add_subcommand("info",
                                       "Describe a data file: format, size, channels, "
                                       "time points, type, spacing, value ranges");
    cmd->add_option("FILE", *input, "Data file")->required();
    cmd->add_flag("--json", *json, "Print one JSON object");
    cmd->add_flag("--no-series", *noSeries, "Describe this file alone, not its time series");
    cmd->callback([input, json, noSeries] {
        ReadOptions ro;
        ro.series = !*noSeries;
        Dataset ds = ReadDataset(*input, ro);
        nlohmann::json j = InfoJson(ds);
        if (*json)
            std::printf("%s\n", j.dump(2).c_str());
        else
            PrintText(j);
    });
}

}  // namespace fluoray::cli
