#include "io/pvxml.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <pugixml.hpp>

#include "core/error.h"
#include "core/text.h"
#include "io/samples.h"
#include "io/slices.h"

namespace fluoray {

namespace {

// The PVStateShard values fluoray uses; each shard overrides what it states.
struct State {
    double umPerPixel[3] = {0, 0, 0};  // X, Y, Z
    double z = 0.0;
    bool hasZ = false;
};

int AxisIndex(const std::string &axis) {
    return axis == "XAxis" ? 0 : axis == "YAxis" ? 1 : axis == "ZAxis" ? 2 : -1;
}

bool Number(const pugi::xml_node &n, double *out) {
    return ParseDouble(n.attribute("value").as_string(), out) && std::isfinite(*out);
}

void ApplyShard(const pugi::xml_node &shard, State *s) {
    // 5.x: <PVStateValue key="micronsPerPixel"><IndexedValue index="XAxis" value=".."/>,
    // <PVStateValue key="positionCurrent"><SubindexedValues index="ZAxis">
    //   <SubindexedValue subindex="0" value=".."/>...
    for (pugi::xml_node v : shard.children("PVStateValue")) {
        const std::string key = v.attribute("key").as_string();
        if (key == "micronsPerPixel") {
            for (pugi::xml_node iv : v.children("IndexedValue")) {
                const int a = AxisIndex(iv.attribute("index").as_string());
                double d = 0;
                if (a >= 0 && Number(iv, &d) && d > 0) s->umPerPixel[a] = d;
            }
        } else if (key == "positionCurrent") {
            for (pugi::xml_node sv : v.children("SubindexedValues")) {
                if (std::string(sv.attribute("index").as_string()) != "ZAxis") continue;
                double sum = 0, d = 0;
                bool any = false;
                for (pugi::xml_node x : sv.children("SubindexedValue"))
                    if (Number(x, &d)) sum += d, any = true;
                if (any) s->z = sum, s->hasZ = true;
            }
        }
    }
    // 4.x: <Key key="micronsPerPixel_XAxis" value=".."/>, <Key key="positionCurrent_ZAxis" ..>.
    for (pugi::xml_node k : shard.children("Key")) {
        const std::string key = k.attribute("key").as_string();
        double d = 0;
        if (!Number(k, &d)) continue;
        if (key.rfind("micronsPerPixel_", 0) == 0) {
            const int a = AxisIndex(key.substr(16));
            if (a >= 0 && d > 0) s->umPerPixel[a] = d;
        } else if (key == "positionCurrent_ZAxis") {
            s->z = d, s->hasZ = true;
        }
    }
}

struct Frame {
    State state;
    std::map<int, std::string> files;  // channel → path
};

}  // namespace

Dataset ReadPvxml(const std::string &path, const ReadOptions &options) {
    pugi::xml_document doc;
    const pugi::xml_parse_result r = doc.load_file(path.c_str());
    if (!r)
        throw FileError(path, std::string("XML does not parse: ") + r.description() +
                                  " at offset " + std::to_string(r.offset));
    const pugi::xml_node scan = doc.child("PVScan");
    if (!scan) throw FileError(path, "not a PrairieView file (no PVScan element)");

    // Step 1: sequences and frames, each frame with its state and its channel files.
    State fileState;
    ApplyShard(scan.child("PVStateShard"), &fileState);
    const std::string folder = DirName(path);
    std::vector<std::vector<Frame>> sequences;
    std::vector<std::string> types;
    std::set<int> channelSet;
    for (pugi::xml_node seq : scan.children("Sequence")) {
        State seqState = fileState;
        ApplyShard(seq.child("PVStateShard"), &seqState);
        std::vector<Frame> frames;
        for (pugi::xml_node f : seq.children("Frame")) {
            Frame frame;
            frame.state = seqState;
            ApplyShard(f.child("PVStateShard"), &frame.state);
            for (pugi::xml_node file : f.children("File")) {
                const int channel = file.attribute("channel").as_int(-1);
                const std::string name = file.attribute("filename").as_string();
                if (channel < 0 || name.empty())
                    throw FileError(path, "a File element of sequence " +
                                              std::to_string(sequences.size() + 1) +
                                              " lacks its channel or filename");
                if (!frame.files.emplace(channel, name[0] == '/' ? name : folder + name).second)
                    throw FileError(path,
                                    "a frame names channel " + std::to_string(channel) + " twice");
                channelSet.insert(channel);
            }
            if (!frame.files.empty()) frames.push_back(std::move(frame));
            if (frames.size() > (size_t(1) << 24)) throw FileError(path, "too many frames");
        }
        if (!frames.empty()) {
            sequences.push_back(std::move(frames));
            types.push_back(seq.attribute("type").as_string());
        }
    }
    if (sequences.empty()) throw FileError(path, "no Sequence with Frame files");

    // Step 2: which axis the frames run along. Several sequences: time points of z stacks.
    // One sequence of frames at one z position (or a timed series): time points.
    bool framesAreTime = false;
    if (sequences.size() == 1 && sequences[0].size() > 1) {
        const std::vector<Frame> &f = sequences[0];
        bool sameZ = true;
        for (const Frame &fr : f)
            sameZ = sameZ && fr.state.hasZ == f[0].state.hasZ && fr.state.z == f[0].state.z;
        const std::string &type = types[0];
        framesAreTime = type.find("ZSeries") == std::string::npos &&
                        (sameZ || type.find("Timed") != std::string::npos);
    }
    const size_t planes = framesAreTime ? 1 : sequences[0].size();
    const size_t frames = framesAreTime ? sequences[0].size() : sequences.size();
    for (size_t s = 0; s < sequences.size(); ++s)
        if (!framesAreTime && sequences[s].size() != planes)
            throw FileError(path, "sequence " + std::to_string(s + 1) + " has " +
                                      std::to_string(sequences[s].size()) +
                                      " frames, sequence 1 has " + std::to_string(planes));
    const std::vector<int> channels(channelSet.begin(), channelSet.end());

    // Step 3: the grid of plane files, t × c × z, each present.
    std::vector<std::string> files;
    files.reserve(planes * frames * channels.size());
    for (size_t t = 0; t < frames; ++t)
        for (int ch : channels)
            for (size_t z = 0; z < planes; ++z) {
                const Frame &f = framesAreTime ? sequences[0][t] : sequences[t][z];
                auto it = f.files.find(ch);
                if (it == f.files.end())
                    throw FileError(path,
                                    "channel " + std::to_string(ch) + " has no file in " +
                                        (framesAreTime ? "frame " + std::to_string(t + 1)
                                                       : "sequence " + std::to_string(t + 1) +
                                                             ", frame " + std::to_string(z + 1)));
                if (!FileExists(it->second))
                    throw FileError(path, "plane file " + it->second + " (channel " +
                                              std::to_string(ch) + ") is missing");
                files.push_back(it->second);
            }
    DatasetInfo first;
    Dataset dataset =
        ReadPlaneGrid(path, files, int(planes), int(channels.size()), int(frames), options, &first);
    DatasetInfo &info = dataset.info;
    info.format = "pvxml";

    // Step 4: spacing from the state shards.
    const State &s0 = sequences[0][0].state;
    glm::dvec3 spacing(1.0);
    std::string calibrated;
    if (s0.umPerPixel[0] > 0 && s0.umPerPixel[1] > 0) {
        spacing.x = s0.umPerPixel[0], spacing.y = s0.umPerPixel[1];
        calibrated = "xy";
    }
    if (planes > 1) {
        const State &a = sequences[0].front().state, &b = sequences[0].back().state;
        const double step = std::fabs(b.z - a.z) / double(planes - 1);
        if (a.hasZ && b.hasZ && step > 0) {
            spacing.z = step, calibrated += "z";
        } else if (s0.umPerPixel[2] > 0) {
            spacing.z = s0.umPerPixel[2], calibrated += "z";
        }
    }
    info.spacing = spacing;
    info.unit = "um";
    info.spacingFromFile = calibrated == "xyz" || (calibrated == "xy" && planes == 1);
    info.extra.emplace_back("calibrated", calibrated);
    info.extra.emplace_back("pvscan version", scan.attribute("version").as_string());
    info.extra.emplace_back("sequence type", types[0]);
    for (size_t c = 0; c < channels.size() && c < info.channelInfo.size(); ++c)
        info.channelInfo[c].name = "Ch" + std::to_string(channels[c]);
    FinishDataset(&dataset, options);
    return dataset;
}

}  // namespace fluoray
