#include "api/volume_ref.h"

#include "core/error.h"

namespace fluoray {

void CheckVolumeRef(const VolumeRef &ref, int t, int channels, int frames) {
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
    const auto key = std::make_tuple(ref.file, ref.channel, t);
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
