#include "io/jxr.h"

#include <cstring>
#include <vector>

#include "core/error.h"

// jxrlib's headers define min and max as macros; they come after the standard headers
// and the macros are dropped.
#include <JXRGlue.h>
#undef min
#undef max

namespace fluoray {

namespace {

struct Format {
    const PKPixelFormatGUID *guid;
    int channels;
    SampleType type;
    bool bgr;
    const char *name;
};

const Format kFormats[] = {
    {&GUID_PKPixelFormat8bppGray, 1, SampleType::U8, false, "8bppGray"},
    {&GUID_PKPixelFormat16bppGray, 1, SampleType::U16, false, "16bppGray"},
    {&GUID_PKPixelFormat32bppGrayFloat, 1, SampleType::F32, false, "32bppGrayFloat"},
    {&GUID_PKPixelFormat24bppBGR, 3, SampleType::U8, true, "24bppBGR"},
    {&GUID_PKPixelFormat24bppRGB, 3, SampleType::U8, false, "24bppRGB"},
    {&GUID_PKPixelFormat48bppRGB, 3, SampleType::U16, false, "48bppRGB"},
};

// Owns the decoder and its memory stream (a decoder initialised with a stream does not
// own it: the stream is closed after the decoder is released).
struct Decoder {
    WMPStream *stream = nullptr;
    PKImageDecode *decode = nullptr;
    ~Decoder() {
        if (decode) decode->Release(&decode);
        if (stream) stream->Close(&stream);
    }
};

}  // namespace

PlaneImage DecodeJxr(const std::string &name, const uint8_t *data, size_t size,
                     uint64_t maxPixels) {
    // The container starts "II" 0xBC (the HD Photo TIFF-like header).
    if (size < 16 || data[0] != 'I' || data[1] != 'I' || data[2] != 0xBC)
        throw FileError(name, "not JPEG XR data (no II 0xBC header)");
    Decoder d;
    if (CreateWS_Memory(&d.stream, const_cast<uint8_t *>(data), size) < 0 ||
        PKImageDecode_Create_WMP(&d.decode) < 0)
        throw FileError(name, "JPEG XR: cannot create a decoder");
    if (d.decode->Initialize(d.decode, d.stream) < 0)
        throw FileError(name, "corrupt JPEG XR data: the header does not decode");
    PKPixelFormatGUID guid;
    I32 width = 0, height = 0;
    d.decode->GetPixelFormat(d.decode, &guid);
    d.decode->GetSize(d.decode, &width, &height);
    const Format *format = nullptr;
    for (const Format &f : kFormats)
        if (std::memcmp(&guid, f.guid, sizeof guid) == 0) format = &f;
    if (!format) throw FileError(name, "JPEG XR pixel format not supported");
    if (width <= 0 || height <= 0 || uint64_t(width) * uint64_t(height) > maxPixels)
        throw FileError(name, "JPEG XR image of " + std::to_string(width) + "x" +
                                  std::to_string(height) + " pixels is not readable here");

    // jxrlib writes whole macroblocks (16 x 16): the buffer is padded to them, then cropped.
    const size_t sampleBytes = SampleBytes(format->type);
    const size_t pixelBytes = sampleBytes * size_t(format->channels);
    const size_t paddedW = (size_t(width) + 15) / 16 * 16,
                 paddedH = (size_t(height) + 15) / 16 * 16;
    const size_t stride = paddedW * pixelBytes;
    std::vector<uint8_t> padded(stride * paddedH);
    PKRect rect = {0, 0, width, height};
    if (d.decode->Copy(d.decode, &rect, padded.data(), U32(stride)) < 0)
        throw FileError(name, std::string("corrupt JPEG XR data (") + format->name + ")");

    PlaneImage out;
    out.width = width, out.height = height, out.channels = format->channels;
    out.type = format->type;
    const size_t rowBytes = size_t(width) * pixelBytes;
    out.samples.resize(rowBytes * size_t(height));
    for (I32 y = 0; y < height; ++y) {
        uint8_t *dst = out.samples.data() + size_t(y) * rowBytes;
        std::memcpy(dst, padded.data() + size_t(y) * stride, rowBytes);
        if (format->bgr)
            for (I32 x = 0; x < width; ++x) std::swap(dst[3 * x], dst[3 * x + 2]);
    }
    return out;
}

}  // namespace fluoray
