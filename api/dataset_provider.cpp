#include "api/dataset_provider.h"

#include "api/level_of_detail.h"
#include "io/multiscale.h"

#include "core/error.h"
#include "io/format.h"
#include "io/lazy_dataset.h"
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

bool DatasetProvider::IsMultiscale(const std::string &address) {
    auto it = multiscale_.find(address);
    if (it == multiscale_.end()) {
        ReadOptions o;
        it = multiscale_.emplace(address, IsMultiscalePath(ResolveDatasetAddress(address, &o)))
                 .first;
    }
    return it->second;
}

DatasetInfo DatasetProvider::Info(const std::string &address) {
    if (budget_ > 0 && !datasets_.count(address) && !IsMultiscale(address)) {
        // Headers only for a volume the out-of-core path will read brick by brick.
        VolumeRef ref;
        SplitDatasetAddress(address, &ref.file, &ref.series);
        if (bricks_.Get(ref, 0)) {
            ReadOptions o = options_;
            const std::string path = ResolveDatasetAddress(address, &o);
            return LazyDataset::Open(path, o)->Info();
        }
    }
    if (!IsMultiscale(address) || datasets_.count(address)) return Load(address).info;
    auto it = headers_.find(address);
    if (it == headers_.end()) {
        ReadOptions o = options_;
        const std::string path = ResolveDatasetAddress(address, &o);
        auto image = OpenMultiscale(path, o);
        Dataset shell;
        shell.info = LevelDatasetInfo(*image, o.level >= 0 ? RequestedLevel(*image, o) : 0);
        if (o.defaultSpacing) ApplySpacingDefaults(shell);
        it = headers_.emplace(address, shell.info).first;
    }
    return it->second;
}

void DatasetProvider::BeginFrame(const Scene &scene) {
    if (options_.level >= 0) return;  // forced: ReadDataset reads that level
    for (const auto &[address, level] : FrameLevels(scene, *this, -1)) frameLevel_[address] = level;
}

std::shared_ptr<const BrickSource> DatasetProvider::Bricks(const VolumeRef &ref, int frame) {
    if (budget_ == 0) return nullptr;
    const std::string address = DatasetAddress(ref);
    if (options_.level >= 0 || datasets_.count(address) || !IsMultiscale(address))
        return bricks_.Get(ref, frame);
    auto fl = frameLevel_.find(address);
    const int level = fl == frameLevel_.end() ? 0 : fl->second;
    VolumeRef r = ref;
    if (level > 0) {
        // The spacing Get gives the level: level 0's extent over the level's size.
        DatasetInfo base = Info(address);
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        r.spacing = LevelSpacing(base, level);
    }
    return bricks_.Get(r, frame, level);
}

int DatasetProvider::LevelOf(const std::string &address) const {
    auto it = levelData_.find(address);
    return it == levelData_.end() ? -1 : it->second.first;
}

const Volume &DatasetProvider::Get(const VolumeRef &refIn, int frame) {
    CheckSeries(refIn);
    // A file and series: the key of every lookup below, so series and levels compose.
    const std::string address = DatasetAddress(refIn);
    if (options_.level < 0 && IsMultiscale(address) && !datasets_.count(address)) {
        // One level in memory per dataset: the frame's (level 0 before any BeginFrame).
        const DatasetInfo header = Info(address);
        auto fl = frameLevel_.find(address);
        const int level = fl == frameLevel_.end() ? 0 : fl->second;
        auto it = levelData_.find(address);
        if (it == levelData_.end() || it->second.first != level) {
            if (it != levelData_.end()) levelData_.erase(it);  // before reading the next
            ReadOptions o = options_;
            o.level = level;
            it = levelData_.emplace(address, std::make_pair(level, ReadDataset(address, o))).first;
        }
        const Dataset &ds = it->second.second;
        const int t = refIn.frame >= 0 ? refIn.frame : frame;
        CheckVolumeRef(refIn, t, ds.info.channels, ds.info.frames);
        // Every level spans level 0's extent (api/level_of_detail.h).
        VolumeRef ref = refIn;
        DatasetInfo base = header;
        if (ref.spacing != glm::dvec3(0.0)) base.spacing = ref.spacing;
        ref.spacing = LevelSpacing(base, level);
        return respaced_.Get(ds.At(ref.channel, t), ref, t);
    }
    const VolumeRef &ref = refIn;
    const Dataset &ds = Load(address);
    const int t = ref.frame >= 0 ? ref.frame : frame;
    CheckVolumeRef(ref, t, ds.info.channels, ds.info.frames);
    // The dataset outlives the view: it stays in datasets_ as long as this provider.
    return respaced_.Get(ds.At(ref.channel, t), ref, t);
}

}  // namespace fluoray
