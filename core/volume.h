// Volume: one channel at one time point, a dense 3D grid of u8, u16 or f32 voxels.
//
// Conventions, stated once:
// - Voxel (x, y, z) is stored at index x + nx·(y + ny·z): x fastest, z slowest.
// - Voxel centres lie at integer index coordinates; in world space (microns) voxel i
//   covers [i·s, (i+1)·s], so the volume spans [0, n·s] per axis (spec section 9).
// - The normalised raw sample x of the spec is value/255 (u8), value/65535 (u16), or
//   (value − min)/(max − min) over valueRange (f32). The spec's scalar scale s is 1 for
//   u8 and f32, 65535/maxValue for u16 (see ScalarScale).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "core/box.h"
#include "core/voxel_buffer.h"

namespace fluoray {

enum class VoxelType { U8, U16, F32 };

const char *VoxelTypeName(VoxelType type);  // "u8", "u16", "f32"
size_t VoxelBytes(VoxelType type);

struct Volume {
    // Volume Public Methods
    Volume() = default;
    // Allocates zeroed storage; throws fluoray::Error on absurd sizes.
    Volume(glm::ivec3 size, VoxelType type, glm::dvec3 spacing = glm::dvec3(1.0),
           std::string unit = "um");

    size_t VoxelCount() const { return size_t(size.x) * size_t(size.y) * size_t(size.z); }
    size_t Index(int x, int y, int z) const {
        return size_t(x) + size_t(size.x) * (size_t(y) + size_t(size.y) * size_t(z));
    }
    // Raw stored value as float (no normalisation).
    float Value(int x, int y, int z) const;
    void SetValue(int x, int y, int z, float value);

    template <typename T>
    T *Data() {
        return reinterpret_cast<T *>(bytes.data());
    }
    template <typename T>
    const T *Data() const {
        return reinterpret_cast<const T *>(bytes.data());
    }

    // World-space (physical) bounds: [0, size·spacing].
    Box WorldBounds() const;

    // Scans the voxels and sets dataMin/dataMax.
    void ComputeRange();

    // Volume Public Members
    glm::ivec3 size{0};
    VoxelType type = VoxelType::U8;
    glm::dvec3 spacing{1.0};  // voxel size in `unit` per axis
    std::string unit = "um";
    // Owned or borrowed (VoxelBuffer::Borrow); resize() does not zero.
    VoxelBuffer bytes;

    float dataMin = 0.0f, dataMax = 0.0f;  // measured over the voxels (ComputeRange)
    // Maximum stated by the file (ImageJ max=, bits used such as 12 → 4095); 0 = none.
    float headerMax = 0.0f;
    // The stated maximum stands even where the data exceed it (MaxValue): FluoRender 2.26
    // takes an ImageJ hyperstack's max= as the 16-bit maximum without looking at the data.
    bool headerMaxHolds = false;
    // For f32 volumes: the [min, max] that maps to x in [0, 1]. Defaults to the data range.
    float rangeMin = 0.0f, rangeMax = 1.0f;
};

// A volume that shows `volume`'s voxels without copying them (VoxelBuffer::Borrow), with
// every other member copied: for the same voxels under another voxel size. `owner` keeps
// the voxels alive; null when the caller guarantees they outlive the view.
Volume SharedVoxels(const Volume &volume, std::shared_ptr<const void> owner);

// The spec's maximum value for 16-bit data: the header's stated maximum, or the data's
// maximum where the data exceed it or no header value exists (spec section 7), except
// that a maximum that holds (headerMaxHolds) is kept whatever the data reach: data above
// it saturate, as in FluoRender.
float MaxValue(const Volume &volume);

// Affine map from a raw stored value to the spec's normalised x: x = raw·scale + bias.
struct ValueNormalization {
    float scale = 1.0f;
    float bias = 0.0f;
};
ValueNormalization Normalization(const Volume &volume);

// The spec's s (before the sign flip for invert): 1 for u8/f32, 65535/max for u16.
float ScalarScale(const Volume &volume);

}  // namespace fluoray
