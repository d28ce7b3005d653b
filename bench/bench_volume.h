// The benchmark scene shared by bench/raymarch_bench.cpp and bench/fluoray_race.cpp: a
// confocal-like u16 volume generated from fixed seeds (nuclei, filaments and spots on a
// noisy background, merged into one channel), the race's transfer functions and camera.
// Anyone can regenerate the same voxels; nothing here reads a file.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>

#include "core/camera.h"
#include "core/phantom.h"
#include "core/transfer_function.h"
#include "raymarch/march_settings.h"

namespace fluoray {

// Phantom counts scale with the xy area so that about a fifth of the voxels are above
// the background level whatever the size (measured: 23% above kBenchBackground at 512×512×128, seed
// 1).
inline Volume MakeBenchVolume(glm::ivec3 size, uint32_t seed = 1) {
    PhantomSettings ps;
    ps.size = size;
    ps.spacing = glm::dvec3(1.0);  // sample distance 1 voxel = 1 world unit on both sides
    ps.channels = 3;
    ps.seed = seed;
    double area = double(size.x) * double(size.y) / (192.0 * 192.0);
    ps.nuclei = std::max(4, int(14 * area * 0.25));
    ps.filaments = std::max(4, int(24 * area * 0.5));
    ps.spots = std::max(50, int(300 * area * 0.5));
    Dataset ds = MakePhantom(ps);
    // One channel: the voxelwise maximum of the three (noise background included).
    Volume v = std::move(ds.volumes[0]);
    uint16_t *a = v.Data<uint16_t>();
    for (size_t c = 1; c < ds.volumes.size(); ++c) {
        const uint16_t *b = ds.volumes[c].Data<uint16_t>();
        for (size_t i = 0; i < v.VoxelCount(); ++i) a[i] = std::max(a[i], b[i]);
    }
    v.ComputeRange();
    v.headerMax = ps.fullScale;
    return v;
}

// The background level as a fraction of full scale (v = value/4095): mean 0.04 plus noise
// of up to 0.02, in each of the three merged channels.
constexpr float kBenchBackground = 0.07f;

// DVR: transparent below the background level, sample distance 1 voxel, default gamma.
inline TransferFunction BenchTransferFunction(RenderMode mode) {
    TransferFunction tf;
    tf.sampleRate = 1.0f;
    tf.low = kBenchBackground;
    tf.alpha = mode == RenderMode::Dvr ? 0.7f : 1.0f;
    tf.color = {0.3f, 1.0f, 0.4f};
    return tf;
}

inline MarchSettings BenchMarchSettings(RenderMode mode) {
    MarchSettings ms;
    ms.mode = mode;
    ms.interpolation = Interpolation::Linear;
    return ms;
}

// Azimuth 30°, elevation 20°, zoom 1.4; perspective: 30° vertical field of view.
inline Camera BenchCamera(const Volume &v, Projection projection, int width, int height) {
    CameraSettings cs;
    cs.angles = {30.0, 20.0, 0.0};
    cs.zoom = 1.4;
    cs.projection = projection;
    cs.fovYDeg = 30.0;
    return OrbitCamera(v.WorldBounds(), cs, width, height);
}

// Peak resident memory of this process in bytes (VmHWM of /proc/self/status), 0 if unknown.
inline size_t PeakRssBytes() {
    FILE *f = std::fopen("/proc/self/status", "r");
    if (!f) return 0;
    char line[256];
    size_t kb = 0;
    while (std::fgets(line, sizeof line, f))
        if (std::strncmp(line, "VmHWM:", 6) == 0) kb = std::strtoull(line + 6, nullptr, 10);
    std::fclose(f);
    return kb * 1024;
}

}  // namespace fluoray
