// The name of the Highway target the run-time dispatch picks, compiled once per target by
// foreach_target like the kernels it names (raymarch/packet_march.cpp).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raymarch/simd_sample.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

#include <atomic>
#include <cstdint>

#include "raymarch/simd_sample.h"

HWY_BEFORE_NAMESPACE();
namespace fluoray {
namespace HWY_NAMESPACE {

const char *TargetName() {
    return hwy::TargetName(HWY_TARGET);
}

}  // namespace HWY_NAMESPACE
}  // namespace fluoray
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace fluoray {

HWY_EXPORT(TargetName);

const char *SimdTargetName() {
    return HWY_DYNAMIC_DISPATCH(TargetName)();
}

namespace {
std::atomic<bool> forceWide{false};

// Units a 32-bit unsigned offset counts: u8 and u16 bytes, float elements.
uint64_t OffsetUnits(const VoxelView &view) {
    return view.type == VoxelType::F32 ? view.bytes / 4 : view.bytes;
}
}  // namespace

bool SimdSampleSupports(const VoxelView &view) {
    // A volume of under 4 bytes has no 32-bit word to load; the 64-bit addressing forms a
    // voxel's row (iz·ny + iy) in 32 bits.
    const uint64_t limit = uint64_t(1) << 32;
    return view.size.x >= 1 && view.size.y >= 1 && view.size.z >= 1 && view.bytes >= 4 &&
           uint64_t(view.size.y) * uint64_t(view.size.z) <= limit;
}

bool UseWideOffsets(const VoxelView &view) {
    if (view.bytes < 8) return false;  // (an 8-byte load; such a volume is far below 4 GiB)
    return OffsetUnits(view) > (uint64_t(1) << 32) || forceWide.load(std::memory_order_relaxed);
}

void ForceWideOffsetsForTest(bool force) {
    forceWide.store(force);
}

}  // namespace fluoray
#endif  // HWY_ONCE
