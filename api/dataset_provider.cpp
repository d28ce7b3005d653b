#include "api/dataset_provider.h"

#include "core/error.h"
#include "io/format.h"
#include "io/mesh_file.h"

namespace fluoray {

const Dataset &DatasetProvider::Load(const std::string &file) {
    auto it = datasets_.find(file);
    if (it == datasets_.end()) it = datasets_.emplace(file, ReadDataset(file, options_)).first;
    return it->second;
}

const Mesh &DatasetProvider::GetMesh(const std::string &file) {
    auto it = meshes_.find(file);
    if (it == meshes_.end()) it = meshes_.emplace(file, ReadMesh(file)).first;
    return it->second;
}

void DatasetProvider::Add(const std::string &name, Dataset dataset) {
    datasets_[name] = std::move(dataset);
}

const Volume &DatasetProvider::Get(const VolumeRef &ref, int frame) {
    const Dataset &ds = Load(ref.file);
    int t = ref.frame >= 0 ? ref.frame : frame;
    if (ref.channel < 0 || ref.channel >= ds.info.channels)
        throw FileError(ref.file, "channel " + std::to_string(ref.channel) + " does not exist (" +
                                      std::to_string(ds.info.channels) + " channels)");
    if (t < 0 || t >= ds.info.frames)
        throw FileError(ref.file, "time point " + std::to_string(t) + " does not exist (" +
                                      std::to_string(ds.info.frames) + " time points)");
    if (!(ref.spacing.x > 0.0 && ref.spacing.y > 0.0 && ref.spacing.z > 0.0))
        return ds.At(ref.channel, t);
    // A project's voxel size (FluoRender's res) replaces the file's.
    auto key = std::make_tuple(ref.file, ref.channel, t);
    auto it = respaced_.find(key);
    if (it == respaced_.end() || it->second.spacing != ref.spacing) {
        Volume v = ds.At(ref.channel, t);
        v.spacing = ref.spacing;
        it = respaced_.insert_or_assign(key, std::move(v)).first;
    }
    return it->second;
}

}  // namespace fluoray
