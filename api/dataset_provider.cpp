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
    const int t = ref.frame >= 0 ? ref.frame : frame;
    CheckVolumeRef(ref, t, ds.info.channels, ds.info.frames);
    // The dataset outlives the view: it stays in datasets_ as long as this provider.
    return respaced_.Get(ds.At(ref.channel, t), ref, t);
}

}  // namespace fluoray
