#include "python/held_provider.h"

#include <algorithm>

#include "api/volume_ref.h"
#include "core/error.h"
#include "io/format.h"

namespace fluoray::python {

void HeldProvider::AddDataset(const std::string &name, std::shared_ptr<const Dataset> dataset) {
    datasets_[name] = std::move(dataset);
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

const Volume &HeldProvider::Get(const VolumeRef &ref, int frame) {
    CheckSeries(ref);
    auto it = datasets_.find(DatasetAddress(ref));
    if (it == datasets_.end())
        throw Error(ref.file +
                    ": no such dataset in the scene, nor such a file (add data with "
                    "Scene.add_data)");
    const Dataset &d = *it->second;
    const int t = ref.frame >= 0 ? ref.frame : frame;
    if (ref.channel < 0 || ref.channel >= d.info.channels)
        throw Error(ref.file + ": channel " + std::to_string(ref.channel) + " is outside 0 to " +
                    std::to_string(d.info.channels - 1));
    if (t < 0 || t >= d.info.frames)
        throw Error(ref.file + ": time point " + std::to_string(t) + " is outside 0 to " +
                    std::to_string(d.info.frames - 1));
    const Volume &v = d.At(ref.channel, t);
    // What the scene and a movie change: the spacing, and the value range.
    const glm::dvec3 spacing = ref.spacing == glm::dvec3(0.0) ? v.spacing : ref.spacing;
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
    auto key = std::make_tuple(DatasetAddress(ref), ref.channel, t, spacing.x, spacing.y, spacing.z,
                               fixed ? rangeFrame : -1);
    auto found = adjusted_.find(key);
    if (found != adjusted_.end()) return found->second;
    Volume a;
    a.size = v.size, a.type = v.type, a.spacing = spacing, a.unit = v.unit;
    a.dataMin = v.dataMin, a.dataMax = v.dataMax;
    a.headerMax = headerMax, a.headerMaxHolds = v.headerMaxHolds;
    a.rangeMin = rangeMin, a.rangeMax = rangeMax;
    // The same voxels, borrowed: the held dataset outlives the map.
    a.bytes =
        VoxelBuffer::Borrow(const_cast<std::byte *>(v.bytes.data()), v.bytes.size(), it->second);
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
