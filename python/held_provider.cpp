#include "python/held_provider.h"

#include <algorithm>

#include "api/level_of_detail.h"
#include "api/volume_ref.h"
#include "core/error.h"
#include "io/format.h"

namespace fluoray::python {

void HeldProvider::AddDataset(const std::string &name, std::shared_ptr<const Dataset> dataset) {
    datasets_[name] = std::move(dataset);
    levelData_.erase(name);
    // Adjusted borrows of a replaced dataset would show the old voxels.
    for (auto it = adjusted_.begin(); it != adjusted_.end();)
        it = std::get<0>(it->first) == name ? adjusted_.erase(it) : std::next(it);
}

void HeldProvider::AddMesh(const std::string &name, std::shared_ptr<const Mesh> mesh) {
    meshes_[name] = std::move(mesh);
    meshSceneCache = {};
}

std::shared_ptr<const Dataset> HeldProvider::FindDataset(const std::string &name) const {
    auto it = datasets_.find(name);
    return it == datasets_.end() ? nullptr : it->second;
}

namespace {

// A dataset read from a multiresolution file (fluoray.open, LoadFile): its other levels
// can be read from info.path.
bool IsMultiscaleFile(const Dataset &d) {
    return d.info.levels.size() > 1 && !d.info.path.empty();
}

}  // namespace

void HeldProvider::BeginFrame(const Scene &scene) {
    frameLevel_.clear();
    // Only held files have levels (and FrameLevels reads every channel's header): a name
    // not held is left for Get to refuse.
    bool anyFile = false;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels) {
            if (!g.visible || !c.visible) continue;
            auto it = datasets_.find(DatasetAddress(c.source));
            if (it == datasets_.end()) return;
            anyFile = anyFile || IsMultiscaleFile(*it->second);
        }
    if (!anyFile) return;
    for (const auto &[address, level] : FrameLevels(scene, *this, -1)) frameLevel_[address] = level;
}

int HeldProvider::LevelOf(const std::string &address) const {
    auto it = frameLevel_.find(address);
    return it == frameLevel_.end() ? 0 : it->second;
}

const Volume &HeldProvider::Get(const VolumeRef &ref, int frame) {
    CheckSeries(ref);
    const std::string address = DatasetAddress(ref);
    auto it = datasets_.find(address);
    if (it == datasets_.end())
        throw Error(ref.file +
                    ": no such dataset in the scene, nor such a file (add data with "
                    "Scene.add_data)");
    // The frame's level of a multiresolution file: read once, kept while frames show it.
    const int level = LevelOf(address);
    std::shared_ptr<const Dataset> held = it->second;
    glm::dvec3 levelSpacing(0.0);
    if (level > 0) {
        auto ld = levelData_.find(address);
        if (ld == levelData_.end() || ld->second.first != level) {
            // Views of the level shown before hold its voxels: let them go first.
            for (auto a = adjusted_.begin(); a != adjusted_.end();)
                a = std::get<0>(a->first) == address && std::get<7>(a->first) > 0
                        ? adjusted_.erase(a)
                        : std::next(a);
            if (ld != levelData_.end()) levelData_.erase(ld);
            ReadOptions o;
            o.level = level;
            ld = levelData_
                     .emplace(address, std::make_pair(level, std::make_shared<const Dataset>(
                                                                 ReadDataset(held->info.path, o))))
                     .first;
        }
        // Every level spans level 0's extent (api/level_of_detail.h).
        DatasetInfo base = held->info;
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        levelSpacing = LevelSpacing(base, level);
        held = ld->second.second;
    }
    const Dataset &d = *held;
    const int t = ref.frame >= 0 ? ref.frame : frame;
    if (ref.channel < 0 || ref.channel >= d.info.channels)
        throw Error(ref.file + ": channel " + std::to_string(ref.channel) + " is outside 0 to " +
                    std::to_string(d.info.channels - 1));
    if (t < 0 || t >= d.info.frames)
        throw Error(ref.file + ": time point " + std::to_string(t) + " is outside 0 to " +
                    std::to_string(d.info.frames - 1));
    const Volume &v = d.At(ref.channel, t);
    // What the scene and a movie change: the spacing, and the value range.
    const glm::dvec3 spacing = level > 0                        ? levelSpacing
                               : ref.spacing == glm::dvec3(0.0) ? v.spacing
                                                                : ref.spacing;
    float headerMax = v.headerMax, rangeMin = v.rangeMin, rangeMax = v.rangeMax;
    const bool fixed = rangeFrame >= 0 && rangeFrame < d.info.frames;
    if (fixed) {
        const Volume &r = d.At(ref.channel, rangeFrame);
        if (v.type == VoxelType::U16) headerMax = std::max(v.headerMax, MaxValue(r));
        if (v.type == VoxelType::F32) rangeMin = r.rangeMin, rangeMax = r.rangeMax;
    }
    if (spacing == v.spacing && headerMax == v.headerMax && rangeMin == v.rangeMin &&
        rangeMax == v.rangeMax)
        return v;
    auto key = std::make_tuple(address, ref.channel, t, spacing.x, spacing.y, spacing.z,
                               fixed ? rangeFrame : -1, level);
    auto found = adjusted_.find(key);
    if (found != adjusted_.end()) return found->second;
    Volume a;
    a.size = v.size, a.type = v.type, a.spacing = spacing, a.unit = v.unit;
    a.dataMin = v.dataMin, a.dataMax = v.dataMax;
    a.headerMax = headerMax, a.headerMaxHolds = v.headerMaxHolds;
    a.rangeMin = rangeMin, a.rangeMax = rangeMax;
    // The same voxels, borrowed: the held dataset outlives the map.
    a.bytes = VoxelBuffer::Borrow(const_cast<std::byte *>(v.bytes.data()), v.bytes.size(), held);
    return adjusted_.emplace(key, std::move(a)).first->second;
}

const Mesh &HeldProvider::GetMesh(const std::string &file) {
    auto it = meshes_.find(file);
    if (it == meshes_.end())
        throw Error(file + ": no such mesh in the scene (add it with Scene.add_mesh)");
    return *it->second;
}

std::shared_ptr<const Dataset> HeldProvider::LoadFile(const std::string &path) {
    if (auto held = FindDataset(path)) return held;
    auto dataset = std::make_shared<const Dataset>(ReadDataset(path));
    AddDataset(path, dataset);
    return dataset;
}

DatasetInfo HeldProvider::Info(const std::string &file) {
    return LoadFile(file)->info;
}

}  // namespace fluoray::python
