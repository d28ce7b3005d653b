#include "api/volume_ref.h"

#include "core/error.h"

namespace fluoray {

void CheckSeries(const VolumeRef &ref) {
    ReadOptions o;
    try {
        SelectSeries(ref.series, &o);
    } catch (const Error &e) {
        throw FileError(ref.file, e.what());
    }
}

std::string DatasetAddress(const VolumeRef &ref) {
    return DatasetAddress(ref.file, ref.series);
}

void CheckVolumeRef(const VolumeRef &ref, int t, int channels, int frames) {
    CheckSeries(ref);
    if (ref.channel < 0 || ref.channel >= channels)
        throw FileError(ref.file, "channel " + std::to_string(ref.channel) + " does not exist (" +
                                      std::to_string(channels) + " channels)");
    if (t < 0 || t >= frames)
        throw FileError(ref.file, "time point " + std::to_string(t) + " does not exist (" +
                                      std::to_string(frames) + " time points)");
}

const Volume &RespacedVolumes::Get(const Volume &volume, const VolumeRef &ref, int t,
                                   std::shared_ptr<const void> owner) {
    if (!(ref.spacing.x > 0.0 && ref.spacing.y > 0.0 && ref.spacing.z > 0.0) ||
        ref.spacing == volume.spacing)
        return volume;
    const auto key = std::make_tuple(DatasetAddress(ref), ref.channel, t);
    auto it = views_.find(key);
    if (it == views_.end() || it->second.spacing != ref.spacing ||
        it->second.bytes.data() != volume.bytes.data()) {
        Volume view = SharedVoxels(volume, std::move(owner));
        view.spacing = ref.spacing;
        it = views_.insert_or_assign(key, std::move(view)).first;
    }
    return it->second;
}

}  // namespace fluoray
