#include "core/brick_source.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"

namespace fluoray {

VolumeHeader HeaderOf(const Volume &v) {
    VolumeHeader h;
    h.size = v.size;
    h.type = v.type;
    h.spacing = v.spacing;
    h.unit = v.unit;
    h.headerMax = v.headerMax;
    h.headerMaxHolds = v.headerMaxHolds;
    h.rangeKnown = true;
    h.dataMin = v.dataMin, h.dataMax = v.dataMax;
    h.rangeMin = v.rangeMin, h.rangeMax = v.rangeMax;
    return h;
}

Volume ShapeOnly(const VolumeHeader &h) {
    Volume v;  // default-constructed: no voxel storage
    v.size = h.size;
    v.type = h.type;
    v.spacing = h.spacing;
    v.unit = h.unit;
    ApplyRange(h, &v);
    return v;
}

void ApplyRange(const VolumeHeader &h, Volume *v) {
    v->headerMax = h.headerMax;
    v->headerMaxHolds = h.headerMaxHolds;
    v->dataMin = h.dataMin, v->dataMax = h.dataMax;
    v->rangeMin = h.rangeMin, v->rangeMax = h.rangeMax;
}

void CheckBrickBox(const BrickSource &source, const VoxelBox &box) {
    const VoxelBox whole = WholeBox(source.Header().size);
    if (box.Empty() || !whole.Contains(box))
        throw FileError(source.Name(), "brick " + BoxText(box) + " is empty or not inside the " +
                                           "volume " + BoxText(whole));
}

Volume CopyBox(const Volume &volume, const VoxelBox &box) {
    const glm::ivec3 s = box.Size();
    Volume out(s, volume.type, volume.spacing, volume.unit);
    out.headerMax = volume.headerMax;
    out.headerMaxHolds = volume.headerMaxHolds;
    out.dataMin = volume.dataMin, out.dataMax = volume.dataMax;
    out.rangeMin = volume.rangeMin, out.rangeMax = volume.rangeMax;
    const size_t vb = VoxelBytes(volume.type);
    const size_t row = size_t(s.x) * vb;
    const std::byte *src = volume.bytes.data();
    std::byte *dst = out.bytes.data();
    for (int z = 0; z < s.z; ++z)
        for (int y = 0; y < s.y; ++y)
            std::memcpy(dst + (size_t(y) + size_t(s.y) * size_t(z)) * row,
                        src + volume.Index(box.lo.x, box.lo.y + y, box.lo.z + z) * vb, row);
    return out;
}

namespace {

class MemorySource final : public BrickSource {
  public:
    explicit MemorySource(std::shared_ptr<const Volume> v)
        : volume_(std::move(v)), header_(HeaderOf(*volume_)) {}
    const VolumeHeader &Header() const override { return header_; }
    Volume Read(const VoxelBox &box) const override {
        CheckBrickBox(*this, box);
        return CopyBox(*volume_, box);
    }
    std::string Name() const override { return "memory"; }
    const Volume *Resident() const override { return volume_.get(); }

  private:
    std::shared_ptr<const Volume> volume_;
    VolumeHeader header_;
};

// Running min/max as Volume::ComputeRange takes them (f32: finite values only).
struct RangeScan {
    float lo = std::numeric_limits<float>::max(), hi = -std::numeric_limits<float>::max();
    bool any = false;

    template <typename T>
    void Add(const T *p, size_t n) {
        for (size_t i = 0; i < n; ++i) {
            const float v = float(p[i]);
            if constexpr (std::is_same_v<T, float>)
                if (!std::isfinite(v)) continue;
            lo = std::min(lo, v), hi = std::max(hi, v), any = true;
        }
    }
};

}  // namespace

std::shared_ptr<BrickSource> InMemoryBrickSource(std::shared_ptr<const Volume> volume) {
    if (!volume) throw Error("InMemoryBrickSource: no volume");
    return std::make_shared<MemorySource>(std::move(volume));
}

void MeasureRange(const BrickSource &source, VolumeHeader *header, size_t slabBytes) {
    const glm::ivec3 size = header->size;
    const size_t plane = size_t(size.x) * size_t(size.y) * VoxelBytes(header->type);
    const int slab = int(std::clamp<size_t>(plane ? slabBytes / plane : 1, 1, size_t(size.z)));
    RangeScan scan;
    for (int z = 0; z < size.z; z += slab) {
        const VoxelBox box{glm::ivec3(0, 0, z),
                           glm::ivec3(size.x, size.y, std::min(z + slab, size.z))};
        const Volume v = source.Read(box);
        switch (v.type) {
            case VoxelType::U8:
                scan.Add(v.Data<uint8_t>(), v.VoxelCount());
                break;
            case VoxelType::U16:
                scan.Add(v.Data<uint16_t>(), v.VoxelCount());
                break;
            case VoxelType::F32:
                scan.Add(v.Data<float>(), v.VoxelCount());
                break;
        }
    }
    header->dataMin = scan.any ? scan.lo : 0.0f;
    header->dataMax = scan.any ? scan.hi : 0.0f;
    if (header->type == VoxelType::F32 && !header->rangeGiven) {
        header->rangeMin = header->dataMin;
        header->rangeMax =
            header->dataMax > header->dataMin ? header->dataMax : header->dataMin + 1.0f;
    }
    header->rangeKnown = true;
}

}  // namespace fluoray
