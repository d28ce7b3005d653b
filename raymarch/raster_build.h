// The SIMD kernels of PrimaryRaster's per-frame build (primary_raster.h), Highway's, over
// many vertices or triangles at once: ProjectVertices puts vertices into the image's fixed
// point, TriangleCoverage finds which pixel centres small triangles cover and the
// 16×16-pixel bins to list each triangle in. ProjectVertices gives exactly what the scalar
// code gives (the same IEEE double operations in the same order, no contraction, then
// integers), TriangleCoverage exactly the raster's integer inside test, on every target.
// In the benchmark frame (1,000,000 triangles, 1024², 2 threads) the projection takes
// 0.5 ms against 2.1 in scalar code; the coverage makes the build ~3 ms dearer than
// binning boxes, but there are a fifth fewer triangle-bin entries and no small triangle
// has a centre tested again: the frame's hits take ~33 ms against ~42 with boxes binned
// (bench/README.md, mesh_bench and "Design choices").
#pragma once

#include <cstddef>
#include <cstdint>

namespace fluoray {

// The raster's fixed point and bins, one definition for the kernels and primary_raster.cpp:
// a pixel is 2^kFractionBits units (its centre at i + ½), a bin 2^kBinBits pixels wide.
constexpr int kFractionBits = 16;
constexpr int kBinBits = 4;

// An orthographic camera's projection onto the image: pixel x = (q·right)·scaleX +
// centreX with q = p − position (y likewise with down), depth t = q·forward, and fixed
// point with `one` per pixel.
struct Projection2D {
    double position[3], right[3], down[3], forward[3];
    double scaleX, scaleY, centreX, centreY, one;
    double maxPixels;    // a vertex farther out (|x| or |y|, pixels) is out of range
    int64_t int64Range;  // bound of |fixed point| for int64 edge functions
};

// For vertices i < n (positions[3i .. 3i + 2]): out[3i], out[3i + 1] = the fixed-point
// x and y (rounded half away from zero), out[3i + 2] = the double t's bits, by the same
// double operations as PrimaryRaster's scalar projection. *inRange: every vertex within
// maxPixels; *small: every fixed-point coordinate within int64Range (for those done).
// Does the first multiple of the vector length; returns how many.
size_t ProjectVertices(const float *positions, size_t n, const Projection2D &projection,
                       int64_t *out, bool *inRange, bool *small);

// The image's last pixel index in x and y.
struct BinGrid {
    int64_t lastX, lastY;
};

// A triangle with no pixel centre in the image: PrimaryRaster's empty BinRange
// {x0 = 1, x1 = 0, y0 = 1, y1 = 0} as packed below.
constexpr uint64_t kEmptyBins = 0x0000000100000001ull;

// The coverage of a triangle whose box holds at most 4×4 pixel centres: bit 4j + i set
// where the centre of pixel (x0 + i, y0 + j) is inside the triangle and the image, with
// (x0, y0) the first centre of its box, not clamped to the image (CentreRange in
// primary_raster.cpp). "Inside" is PrimaryRaster's: the corners oriented so that every
// edge function is positive inside, a centre on an edge inside only for a top or left
// edge, nothing for a triangle seen edge-on. 0 for a larger box: its centres are left to
// the raster.
constexpr int kMaskSize = 4;

// For triangles i < n (vertex indices triangles[3i .. 3i + 2]; vertex k's fixed-point x
// and y at vertices[3k] and vertices[3k + 1]):
// - masks[i]: the coverage above, or 0 for a larger box;
// - bins[i]: the 16-pixel bins x0, x1, y0, y1 to list the triangle in, as four int16 from
//   the low bits up: for a covered small box the range of the bins its covered centres
//   fall in, for a larger box those of its box's centres clamped to the image; kEmptyBins
//   where no centre is covered (small box) or none lies in the image (larger box).
// Every triangle is done (the last partial vector padded).
void TriangleCoverage(const uint32_t *triangles, size_t n, const int64_t *vertices,
                      const BinGrid &grid, uint64_t *bins, uint16_t *masks);

}  // namespace fluoray
