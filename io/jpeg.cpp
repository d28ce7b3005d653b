// libjpeg reports errors through error_exit, which must not return: it longjmps back to
// the setjmp in Decode. Every C++ object Decode owns is created before setjmp and only
// read after it, so no destructor is skipped.
#include "io/jpeg.h"

#include <csetjmp>
#include <cstdio>

// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/image_io.h"

namespace fluoray {

namespace {

struct ErrorManager {
    jpeg_error_mgr base;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX] = "libjpeg reported no reason";
};

void OnError(j_common_ptr cinfo) {
    auto *err = reinterpret_cast<ErrorManager *>(cinfo->err);
    err->base.format_message(cinfo, err->message);
    std::longjmp(err->jump, 1);
}
void OnMessage(j_common_ptr, int) {}

enum class Stage { Header, Pixels, Done };

// The libjpeg part: returns the stage reached; on failure, err->message says why.
// `rows` and `out` are owned by the caller.
Stage Decode(jpeg_decompress_struct *cinfo, ErrorManager *err, const uint8_t *data, size_t size,
             uint64_t maxPixels, PlaneImage *out, const char **refusal) {
    volatile Stage stage = Stage::Header;
    if (setjmp(err->jump)) return stage;
    jpeg_create_decompress(cinfo);
    jpeg_mem_src(cinfo, data, (unsigned long)size);
    jpeg_read_header(cinfo, TRUE);
    if (cinfo->data_precision != 8) {
        *refusal = "12-bit JPEG not supported";
        return stage;
    }
    if (cinfo->jpeg_color_space == JCS_CMYK || cinfo->jpeg_color_space == JCS_YCCK) {
        *refusal = "CMYK JPEG not supported";
        return stage;
    }
    cinfo->out_color_space = cinfo->num_components == 1 ? JCS_GRAYSCALE : JCS_RGB;
    if (cinfo->image_width == 0 || cinfo->image_height == 0 ||
        uint64_t(cinfo->image_width) * cinfo->image_height > maxPixels) {
        *refusal = "image size not readable";
        return stage;
    }
    jpeg_start_decompress(cinfo);
    stage = Stage::Pixels;
    out->width = int(cinfo->output_width);
    out->height = int(cinfo->output_height);
    out->channels = cinfo->output_components;
    out->type = SampleType::U8;
    const size_t rowBytes = size_t(out->width) * size_t(out->channels);
    out->samples.resize(rowBytes * size_t(out->height));
    while (cinfo->output_scanline < cinfo->output_height) {
        JSAMPROW row = out->samples.data() + rowBytes * cinfo->output_scanline;
        jpeg_read_scanlines(cinfo, &row, 1);
    }
    jpeg_finish_decompress(cinfo);
    stage = Stage::Done;
    return stage;
}

}  // namespace

PlaneImage DecodeJpeg(const std::string &name, const uint8_t *data, size_t size,
                      uint64_t maxPixels) {
    if (size < 3 || data[0] != 0xFF || data[1] != 0xD8)
        throw FileError(name, "not JPEG data (no start-of-image marker)");
    jpeg_decompress_struct cinfo{};
    ErrorManager err{};
    cinfo.err = jpeg_std_error(&err.base);
    err.base.error_exit = OnError;
    err.base.emit_message = OnMessage;
    PlaneImage out;
    const char *refusal = nullptr;
    const Stage stage = Decode(&cinfo, &err, data, size, maxPixels, &out, &refusal);
    const unsigned width = cinfo.image_width, height = cinfo.image_height;
    jpeg_destroy_decompress(&cinfo);
    if (refusal)
        throw FileError(name, std::string("JPEG: ") + refusal + " (" + std::to_string(width) + "x" +
                                  std::to_string(height) + ")");
    if (stage != Stage::Done)
        throw FileError(name, std::string("corrupt JPEG data: ") + err.message);
    return out;
}

PlaneImage ReadJpegPlane(const std::string &path) {
    MappedFile file(path);
    // A JPEG's pixels come from its bytes: allow the codec's best ratios (a flat image
    // reaches a few hundred to one), bounded like every image reader.
    const uint64_t maxPixels = std::min<uint64_t>(kMaxImagePixels, MaxInflatedBytes(file.Size()));
    return DecodeJpeg(path, file.Data(), file.Size(), maxPixels);
}

}  // namespace fluoray
