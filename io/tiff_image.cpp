// Rendered images as TIFF (see tiff.h). Writing uses libtiff directly; reading goes
// through TiffFile, so it shares the stack reader's size checks and error messages.
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>

#include <tiffio.h>

#include "core/error.h"
#include "io/image_io.h"
#include "io/tiff.h"

namespace fluoray {

namespace {

int CaptureError(TIFF *, void *user, const char *, const char *fmt, va_list ap) {
    auto *out = static_cast<std::string *>(user);
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    if (out->size() < 2000) *out += (out->empty() ? "" : "; ") + std::string(buf);
    return 1;
}
int IgnoreWarning(TIFF *, void *, const char *, const char *, va_list) {
    return 1;
}

// round(clamp(v, 0, 1)·scale); NaN → 0.
uint32_t Quantize(float v, float scale) {
    if (!(v > 0.0f)) return 0;
    if (v >= 1.0f) return uint32_t(scale);
    return uint32_t(std::lround(v * scale));
}

}  // namespace

void WriteTiffImage(const std::string &path, const std::string &name, const Image &image,
                    int bits) {
    const size_t w = size_t(image.width), h = size_t(image.height);
    const size_t sampleBytes = size_t(bits / 8), rowBytes = w * 4 * sampleBytes;
    std::string messages;
    TIFFOpenOptions *opts = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetErrorHandlerExtR(opts, CaptureError, &messages);
    TIFFOpenOptionsSetWarningHandlerExtR(opts, IgnoreWarning, nullptr);
    TIFF *tif = TIFFOpenExt(path.c_str(), "w", opts);
    TIFFOpenOptionsFree(opts);
    if (!tif) throw FileError(name, "cannot create TIFF: " + messages);
    const uint16_t extra[1] = {EXTRASAMPLE_UNASSALPHA};  // colour is not premultiplied here
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(w));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(h));
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(4));
    TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, uint16_t(1), extra);
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(bits));
    TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT,
                 uint16_t(bits == 32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, uint16_t(PHOTOMETRIC_RGB));
    TIFFSetField(tif, TIFFTAG_PLANARCONFIG, uint16_t(PLANARCONFIG_CONTIG));
    TIFFSetField(tif, TIFFTAG_COMPRESSION, uint16_t(COMPRESSION_ADOBE_DEFLATE));
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, TIFFDefaultStripSize(tif, 0));
    TIFFSetField(tif, TIFFTAG_SOFTWARE, "fluoray");
    std::vector<uint8_t> row(rowBytes);
    bool ok = true;
    const float scale = bits == 16 ? 65535.0f : 255.0f;
    for (size_t y = 0; y < h && ok; ++y) {
        const float *src = &image.rgba[y * w * 4];
        if (bits == 32) {
            std::memcpy(row.data(), src, rowBytes);
        } else {
            for (size_t i = 0; i < w * 4; ++i) {
                uint32_t q = Quantize(src[i], scale);
                if (bits == 16) {
                    uint16_t v = uint16_t(q);
                    std::memcpy(&row[i * 2], &v, 2);
                } else {
                    row[i] = uint8_t(q);
                }
            }
        }
        ok = TIFFWriteScanline(tif, row.data(), uint32_t(y), 0) == 1;
    }
    ok = ok && TIFFWriteDirectory(tif);
    TIFFClose(tif);
    if (!ok) throw FileError(name, "cannot write TIFF: " + messages);
}

Image ReadTiffImage(const std::string &path) {
    TiffFile file(path);
    const TiffPageInfo &p = file.Page(0);
    CheckImageSize(path, p.width, p.height);
    const bool isFloat = p.sampleFormat == SAMPLEFORMAT_IEEEFP;
    const int spp = p.samplesPerPixel;
    if (spp < 1 || spp > 4 || spp == 2 ||
        !((!isFloat && (p.bitsPerSample == 8 || p.bitsPerSample == 16)) ||
          (isFloat && p.bitsPerSample == 32)))
        throw FileError(path,
                        "not an image TIFF fluoray reads (grey, RGB or RGBA of 8/16-bit"
                        " integers or 32-bit floats)");
    const size_t w = size_t(p.width), h = size_t(p.height), sb = size_t(p.bitsPerSample / 8);
    std::vector<uint8_t> pixels(w * h * size_t(spp) * sb);
    file.ReadPage(0, pixels.data(), pixels.size());
    Image image(p.width, p.height);
    for (size_t i = 0; i < w * h; ++i) {
        float v[4] = {0, 0, 0, 1};
        for (int c = 0; c < spp; ++c) {
            const uint8_t *s = &pixels[(i * size_t(spp) + size_t(c)) * sb];
            if (isFloat) {
                std::memcpy(&v[c], s, 4);
            } else if (sb == 2) {
                uint16_t u;
                std::memcpy(&u, s, 2);
                v[c] = float(u) / 65535.0f;
            } else {
                v[c] = float(*s) / 255.0f;
            }
        }
        if (spp == 1) v[1] = v[2] = v[0];
        std::memcpy(&image.rgba[i * 4], v, sizeof v);
    }
    return image;
}

}  // namespace fluoray
