// PlaneImage: one decoded 2D image in the samples its file stores (grey or RGB, 8 or 16
// bits), for the readers of single images (PNG, JPEG) and of codecs inside other formats
// (JPEG subblocks of CZI).
#pragma once

#include <cstdint>
#include <vector>

#include "io/samples.h"

namespace fluoray {

struct PlaneImage {
    int width = 0, height = 0;
    int channels = 0;  // samples per pixel: 1 grey, 3 RGB
    SampleType type = SampleType::U8;
    // width·height·channels samples, interleaved, rows top to bottom, host byte order.
    std::vector<uint8_t> samples;
};

}  // namespace fluoray
