#include "core/volume.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "core/math.h"

namespace fluoray {

const char *VoxelTypeName(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return "u8";
        case VoxelType::U16:
            return "u16";
        case VoxelType::F32:
            return "f32";
    }
    return "?";
}

size_t VoxelBytes(VoxelType type) {
    switch (type) {
        case VoxelType::U8:
            return 1;
        case VoxelType::U16:
            return 2;
        case VoxelType::F32:
            return 4;
    }
    return 1;
}

Volume::Volume(glm::ivec3 size_, VoxelType type_, glm::dvec3 spacing_, std::string unit_)
    : size(size_), type(type_), spacing(spacing_), unit(std::move(unit_)) {
    if (size.x <= 0 || size.y <= 0 || size.z <= 0)
        throw Error("volume size must be positive, got " + std::to_string(size.x) + "x" +
                    std::to_string(size.y) + "x" + std::to_string(size.z));
    uint64_t n;
    if (!CheckedProduct(uint64_t(size.x), uint64_t(size.y), uint64_t(size.z), VoxelBytes(type),
                        &n) ||
        n > (uint64_t(1) << 40))
        throw Error("volume of " + std::to_string(size.x) + "x" + std::to_string(size.y) + "x" +
                    std::to_string(size.z) + " voxels is too large");
    bytes.assign(size_t(n), std::byte{0});
}

float Volume::Value(int x, int y, int z) const {
    size_t i = Index(x, y, z);
    switch (type) {
        case VoxelType::U8:
            return float(Data<uint8_t>()[i]);
        case VoxelType::U16:
            return float(Data<uint16_t>()[i]);
        case VoxelType::F32:
            return Data<float>()[i];
    }
    return 0.0f;
}

void Volume::SetValue(int x, int y, int z, float value) {
    size_t i = Index(x, y, z);
    switch (type) {
        case VoxelType::U8:
            Data<uint8_t>()[i] = uint8_t(Clamp(value, 0.0f, 255.0f) + 0.5f);
            break;
        case VoxelType::U16:
            Data<uint16_t>()[i] = uint16_t(Clamp(value, 0.0f, 65535.0f) + 0.5f);
            break;
        case VoxelType::F32:
            Data<float>()[i] = value;
            break;
    }
}

Volume SharedVoxels(const Volume &volume, std::shared_ptr<const void> owner) {
    Volume v;
    v.size = volume.size;
    v.type = volume.type;
    v.spacing = volume.spacing;
    v.unit = volume.unit;
    v.dataMin = volume.dataMin, v.dataMax = volume.dataMax;
    v.headerMax = volume.headerMax;
    v.headerMaxHolds = volume.headerMaxHolds;
    v.rangeMin = volume.rangeMin, v.rangeMax = volume.rangeMax;
    // Read, never written, through the view: the renderer only samples.
    v.bytes = VoxelBuffer::Borrow(const_cast<std::byte *>(volume.bytes.data()), volume.bytes.size(),
                                  std::move(owner));
    return v;
}

Box Volume::WorldBounds() const {
    Box b;
    b.lo = glm::vec3(0.0f);
    b.hi = glm::vec3(glm::dvec3(size) * spacing);
    return b;
}

namespace {
template <typename T>
void Range(const T *p, size_t n, float *lo, float *hi) {
    if (n == 0) return;
    T a = p[0], b = p[0];
    for (size_t i = 1; i < n; ++i) {
        a = std::min(a, p[i]);
        b = std::max(b, p[i]);
    }
    *lo = float(a);
    *hi = float(b);
}
}  // namespace

void Volume::ComputeRange() {
    size_t n = VoxelCount();
    dataMin = dataMax = 0.0f;
    switch (type) {
        case VoxelType::U8:
            Range(Data<uint8_t>(), n, &dataMin, &dataMax);
            break;
        case VoxelType::U16:
            Range(Data<uint16_t>(), n, &dataMin, &dataMax);
            break;
        case VoxelType::F32: {
            // Skip NaN and infinities: they carry no range information.
            const float *p = Data<float>();
            float a = std::numeric_limits<float>::max(), b = -a;
            for (size_t i = 0; i < n; ++i)
                if (std::isfinite(p[i])) a = std::min(a, p[i]), b = std::max(b, p[i]);
            if (a <= b) dataMin = a, dataMax = b;
            rangeMin = dataMin;
            rangeMax = dataMax > dataMin ? dataMax : dataMin + 1.0f;
            break;
        }
    }
}

float MaxValue(const Volume &volume) {
    if (volume.headerMaxHolds && volume.headerMax > 0.0f) return volume.headerMax;
    float m = std::max(volume.headerMax, volume.dataMax);
    return m > 0.0f ? m : 1.0f;
}

float ScalarScale(const Volume &volume) {
    if (volume.type == VoxelType::U16) return 65535.0f / MaxValue(volume);
    return 1.0f;
}

ValueNormalization Normalization(const Volume &volume) {
    switch (volume.type) {
        case VoxelType::U8:
            return {1.0f / 255.0f, 0.0f};
        case VoxelType::U16:
            return {1.0f / 65535.0f, 0.0f};
        case VoxelType::F32: {
            float w = volume.rangeMax - volume.rangeMin;
            if (!(w > 0.0f)) w = 1.0f;
            return {1.0f / w, -volume.rangeMin / w};
        }
    }
    return {};
}

}  // namespace fluoray
