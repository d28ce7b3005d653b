#include "python/held_provider.h"

#include "core/error.h"
#include "io/format.h"

namespace fluoray::python {

void HeldProvider::AddDataset(const std::string &name, std::shared_ptr<const Dataset> dataset) {
    datasets_[name] = std::move(dataset);
    // Respaced borrows of a replaced dataset would outlive nothing but stay stale.
    for (auto it = respaced_.begin(); it != respaced_.end();)
        it = std::get<0>(it->first) == name ? respaced_.erase(it) : std::next(it);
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
    auto it = datasets_.find(ref.file);
    if (it == datasets_.end())
        throw Error(ref.file +
                    ": no such dataset in the scene (add it with Scene.add_volume or "
                    "open the file with fluoray.open)");
    const Dataset &d = *it->second;
    const int t = ref.frame >= 0 ? ref.frame : frame;
    if (ref.channel < 0 || ref.channel >= d.info.channels)
        throw Error(ref.file + ": channel " + std::to_string(ref.channel) + " is outside 0 to " +
                    std::to_string(d.info.channels - 1));
    if (t < 0 || t >= d.info.frames)
        throw Error(ref.file + ": time point " + std::to_string(t) + " is outside 0 to " +
                    std::to_string(d.info.frames - 1));
    const Volume &v = d.At(ref.channel, t);
    if (ref.spacing == glm::dvec3(0.0) || ref.spacing == v.spacing) return v;
    // A scene's own voxel size: the same voxels, borrowed (the dataset outlives the map).
    auto key =
        std::make_tuple(ref.file, ref.channel, t, ref.spacing.x, ref.spacing.y, ref.spacing.z);
    auto r = respaced_.find(key);
    if (r != respaced_.end()) return r->second;
    Volume respaced;
    respaced.size = v.size, respaced.type = v.type, respaced.spacing = ref.spacing;
    respaced.unit = v.unit, respaced.dataMin = v.dataMin, respaced.dataMax = v.dataMax;
    respaced.headerMax = v.headerMax, respaced.rangeMin = v.rangeMin;
    respaced.rangeMax = v.rangeMax;
    respaced.bytes =
        VoxelBuffer::Borrow(const_cast<std::byte *>(v.bytes.data()), v.bytes.size(), it->second);
    return respaced_.emplace(key, std::move(respaced)).first->second;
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
