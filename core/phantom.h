// Phantom: a deterministic, confocal-like synthetic dataset for the demo, tests and
// benchmarks: nuclei (textured ellipsoids), filaments (tubes along smooth random
// curves) and small spots, with signal fading with depth and noise on a background.
// The same settings give the same voxels on every machine and thread count (every
// random number comes from a counter-based hash, never from shared generator state).
#pragma once

#include <cstdint>

#include "core/dataset.h"

namespace fluoray {

struct PhantomSettings {
    glm::ivec3 size{192, 192, 64};
    glm::dvec3 spacing{0.4, 0.4, 0.8};
    int channels = 3;  // 1: nuclei only; 2: + filaments; 3: + spots
    VoxelType type = VoxelType::U16;
    uint32_t seed = 1;
    int nuclei = 14;
    int filaments = 24;
    int spots = 300;
    float background = 0.04f;   // mean background, as a fraction of full scale
    float noise = 0.02f;        // noise amplitude, as a fraction of full scale
    float depthFalloff = 0.6f;  // signal at the far face relative to the near face
    float fullScale = 4095.0f;  // u16: the brightest signal (a 12-bit camera by default)
};

Dataset MakePhantom(const PhantomSettings &settings);

// Counter-based hash to [0, 1): the same (seed, a, b) always gives the same number.
float HashUniform(uint32_t seed, uint64_t a, uint64_t b = 0);

}  // namespace fluoray
