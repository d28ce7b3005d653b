// Image: RGBA float32 plus a float32 depth per pixel. ChannelImage: what a ray march of
// one channel (or one depth group) hands to the image-space module.
//
// Conventions, stated once:
// - Pixel (x, y) is at index x + width·y; row 0 is the top of the picture.
// - Colour is premultiplied by alpha until the view-level pass blends it over the
//   background; after that, rgb is the displayed colour and alpha the coverage.
// - Depth is eye-space distance along the camera's forward axis, in world units
//   (microns); pixels that no sample reached hold +infinity.
#pragma once

#include <cstddef>
#include <vector>

#include <glm/glm.hpp>

#include "core/math.h"

namespace fluoray {

// Half-open pixel region [x0, x1) × [y0, y1). The default region means "all".
struct ROI {
    int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
    bool All() const { return x1 <= x0 || y1 <= y0; }
    int Width() const { return x1 - x0; }
    int Height() const { return y1 - y0; }
};

struct Image {
    Image() = default;
    Image(int width_, int height_)
        : width(width_),
          height(height_),
          rgba(size_t(width_) * height_ * 4, 0.0f),
          depth(size_t(width_) * height_, kInfinity) {}

    size_t PixelCount() const { return size_t(width) * size_t(height); }
    size_t Index(int x, int y) const { return size_t(x) + size_t(width) * size_t(y); }
    ROI Full() const { return ROI{0, width, 0, height}; }

    glm::vec4 Pixel(int x, int y) const {
        const float *p = &rgba[Index(x, y) * 4];
        return {p[0], p[1], p[2], p[3]};
    }
    void SetPixel(int x, int y, glm::vec4 c) {
        float *p = &rgba[Index(x, y) * 4];
        p[0] = c.r, p[1] = c.g, p[2] = c.b, p[3] = c.a;
    }
    float Depth(int x, int y) const { return depth[Index(x, y)]; }

    int width = 0, height = 0;
    std::vector<float> rgba;   // 4 floats per pixel
    std::vector<float> depth;  // 1 float per pixel
};

// The per-pixel data of one marched channel. For DVR only `image` is filled; MIP modes
// also carry the maximum sample's value and the colour-map attribute u of that sample
// (spec section 3), so the 2D pass can colour-map it.
struct ChannelImage {
    ChannelImage() = default;
    ChannelImage(int width, int height, bool withMipData) : image(width, height) {
        if (withMipData) {
            maxValue.assign(image.PixelCount(), 0.0f);
            attribute.assign(image.PixelCount(), 0.0f);
        }
    }
    bool HasMipData() const { return !maxValue.empty(); }

    Image image;
    std::vector<float> maxValue;   // t of the brightest sample (spec section 1 step 5)
    std::vector<float> attribute;  // u of that sample, for the colour map
    // For the shadow overlay (spec section 5 step 1): eye-space depth of the nearest
    // sample with t²·A ≥ 0.05, +infinity where none; empty unless requested.
    std::vector<float> surfaceDepth;
    // Eye-space depth range of the volume's bounding box for this view: the near and
    // far planes that window-depth units (spec section 5 step 2) refer to.
    float depthNear = 0.0f, depthFar = 1.0f;
    bool orthographic = true;
};

}  // namespace fluoray
