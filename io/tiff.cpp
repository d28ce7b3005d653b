// TiffFile: one TIFF opened through libtiff's client interface, so that a file on disk and
// bytes in memory go through the same code, and every libtiff message is captured into
// the fluoray::Error we throw instead of being printed.
//
// How the pages are found: we walk the IFD chain ourselves on the raw bytes (header, entry
// count, next-IFD offset) before libtiff parses any directory. That walk is what bounds the
// work a hostile file can cause: it stops at a repeated offset (an IFD loop), refuses more
// than kMaxPages pages and refuses more IFD entries in total than the file has room for,
// so a file with thousands of bogus or overlapping IFDs fails fast instead of making
// libtiff parse the same bytes over and over. libtiff then reads each page's directory by
// its offset (TIFFSetSubDirectory), which is O(1) per page rather than TIFFSetDirectory's
// walk from the start.
//
// TagBytes reads the IFD entry from the raw bytes as well: the same code serves every tag,
// known or private (CZ_LSMINFO 34412, ImageJ's 50838/50839, ...), without depending on how
// libtiff registers anonymous tags or on the per-tag signature of TIFFGetField.
#include "io/tiff.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <unordered_set>

#include <tiffio.h>

#include "core/error.h"
#include "core/math.h"

namespace fluoray {

namespace {

// Limits on what a file may make us do (see the file comment).
constexpr int kMaxPages = 1 << 20;
// Largest single allocation libtiff may make for us (strip/tile buffers, offset arrays).
constexpr tmsize_t kLibtiffMaxAlloc = tmsize_t(1) << 31;
// Largest decoded strip or tile we accept.
constexpr uint64_t kMaxChunkBytes = uint64_t(1) << 31;

// Messages of libtiff calls that have no TIFF handle (rare: inside TIFFClientOpen before
// the handle exists). Per thread, so concurrent readers don't mix their messages.
thread_local std::string tGlobalMessages;

void AppendMessage(std::string *to, const char *module, const char *fmt, va_list ap) {
    char buf[512];
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    if (to->size() > 4000) return;  // a broken file can emit thousands; the first ones say it
    if (!to->empty()) *to += "; ";
    (void)module;
    *to += buf;
}

void GlobalErrorHandler(const char *module, const char *fmt, va_list ap) {
    AppendMessage(&tGlobalMessages, module, fmt, ap);
}

// Silences libtiff's default stderr printing for the whole process, once.
void InstallGlobalHandlers() {
    static std::once_flag once;
    std::call_once(once, [] {
        TIFFSetErrorHandler(GlobalErrorHandler);
        TIFFSetWarningHandler(nullptr);
    });
}

uint16_t Load16(const uint8_t *p, bool big) {
    return big ? uint16_t(p[0] << 8 | p[1]) : uint16_t(p[1] << 8 | p[0]);
}
uint32_t Load32(const uint8_t *p, bool big) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(p[big ? i : 3 - i]) << (8 * (3 - i));
    return v;
}
uint64_t Load64(const uint8_t *p, bool big) {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(p[big ? i : 7 - i]) << (8 * (7 - i));
    return v;
}

// Size in bytes of one element of a TIFF field type, and the unit byte swapping works on.
int TypeSize(uint16_t type, int *swapUnit) {
    switch (type) {
        case 1:
        case 2:
        case 6:
        case 7:
            *swapUnit = 1;
            return 1;  // BYTE ASCII SBYTE UNDEFINED
        case 3:
        case 8:
            *swapUnit = 2;
            return 2;  // SHORT SSHORT
        case 4:
        case 9:
        case 11:
        case 13:
            *swapUnit = 4;
            return 4;  // LONG SLONG FLOAT IFD
        case 5:
        case 10:
            *swapUnit = 4;
            return 8;  // RATIONAL SRATIONAL
        case 12:
        case 16:
        case 17:
        case 18:
            *swapUnit = 8;
            return 8;  // DOUBLE LONG8 SLONG8 IFD8
        default:
            *swapUnit = 1;
            return 0;
    }
}

// Dimensions beyond 2^31 − 1 are clamped; CheckData refuses them anyway.
int ClampToInt(uint32_t v) {
    return int(std::min<uint32_t>(v, 0x7fffffffu));
}

bool HostBigEndian() {
    const uint16_t one = 1;
    uint8_t b;
    std::memcpy(&b, &one, 1);
    return b == 0;
}

}  // namespace

// The bytes behind the TIFF: a memory buffer or a file descriptor read with pread.
struct TiffFile::Impl {
    std::string name;
    const uint8_t *memory = nullptr;
    int fd = -1;
    uint64_t size = 0;
    uint64_t pos = 0;  // libtiff's cursor

    TIFF *tif = nullptr;
    bool bigEndian = false, bigTiff = false;
    std::vector<uint64_t> ifdOffsets;
    std::vector<TiffPageInfo> pages;
    int currentPage = -1;  // page whose directory libtiff has loaded
    std::string messages;  // libtiff errors since the last TakeMessages
    std::mutex mutex;      // libtiff handles are not thread safe

    ~Impl() {
        if (tif) TIFFClose(tif);
        if (fd >= 0) ::close(fd);
    }

    // While the directories are read (Open, one thread), small reads are served from one
    // cached 16 KiB block: the walk and libtiff read each IFD in about seven small
    // pieces, each a system call (57,000 for a 2048-page stack).
    bool caching = false;
    mutable std::vector<uint8_t> block;
    mutable uint64_t blockStart = 0;

    bool Read(uint64_t offset, void *dst, size_t n) const {
        if (offset > size || n > size - offset) return false;
        if (memory) {
            std::memcpy(dst, memory + offset, n);
            return true;
        }
        if (caching && n <= 4096) {
            if (offset < blockStart || offset + n > blockStart + block.size()) {
                const uint64_t start = offset / 4096 * 4096;
                block.resize(size_t(std::min<uint64_t>(16384, size - start)));
                blockStart = start;
                if (!ReadFd(start, block.data(), block.size())) {
                    block.clear();
                    return false;
                }
            }
            if (offset + n <= blockStart + block.size()) {
                std::memcpy(dst, block.data() + (offset - blockStart), n);
                return true;
            }
        }
        return ReadFd(offset, dst, n);
    }

    bool ReadFd(uint64_t offset, void *dst, size_t n) const {
        uint8_t *out = static_cast<uint8_t *>(dst);
        while (n > 0) {
            ssize_t got = ::pread(fd, out, n, off_t(offset));
            if (got < 0 && errno == EINTR) continue;
            if (got <= 0) return false;
            out += got, offset += uint64_t(got), n -= size_t(got);
        }
        return true;
    }

    std::string TakeMessages() {
        std::string m = messages;
        if (!tGlobalMessages.empty()) m += (m.empty() ? "" : "; ") + tGlobalMessages;
        messages.clear();
        tGlobalMessages.clear();
        return m.empty() ? std::string("libtiff reported no reason") : m;
    }

    [[noreturn]] void Fail(int page, const std::string &what) {
        std::string where = page >= 0 ? "page " + std::to_string(page) + ": " : std::string();
        throw FileError(name, where + what);
    }
    [[noreturn]] void FailLibtiff(int page, const std::string &what) {
        Fail(page, what + ": " + TakeMessages());
    }

    void WalkIfds();
    void LoadPage(int page);
    TiffPageInfo ReadInfo(int page);
    void CheckData(int page) const;
};

// libtiff client procedures over Impl.
namespace {

tmsize_t ClientRead(thandle_t h, void *buf, tmsize_t n) {
    auto *impl = static_cast<TiffFile::Impl *>(h);
    if (n <= 0 || impl->pos >= impl->size) return 0;
    size_t want = size_t(std::min<uint64_t>(uint64_t(n), impl->size - impl->pos));
    if (!impl->Read(impl->pos, buf, want)) return -1;
    impl->pos += want;
    return tmsize_t(want);
}
tmsize_t ClientWrite(thandle_t, void *, tmsize_t) {
    return -1;
}
toff_t ClientSeek(thandle_t h, toff_t off, int whence) {
    auto *impl = static_cast<TiffFile::Impl *>(h);
    uint64_t base = whence == SEEK_CUR ? impl->pos : whence == SEEK_END ? impl->size : 0;
    uint64_t p;
    if (__builtin_add_overflow(base, uint64_t(off), &p)) return toff_t(-1);
    impl->pos = p;
    return p;
}
int ClientClose(thandle_t) {
    return 0;
}
toff_t ClientSize(thandle_t h) {
    return static_cast<TiffFile::Impl *>(h)->size;
}
int ClientMap(thandle_t h, void **base, toff_t *size) {
    auto *impl = static_cast<TiffFile::Impl *>(h);
    if (!impl->memory) return 0;  // files are read with pread, never mapped
    *base = const_cast<uint8_t *>(impl->memory);
    *size = impl->size;
    return 1;
}
void ClientUnmap(thandle_t, void *, toff_t) {}

int HandleError(TIFF *, void *user, const char *module, const char *fmt, va_list ap) {
    AppendMessage(&static_cast<TiffFile::Impl *>(user)->messages, module, fmt, ap);
    return 1;  // handled: don't call the global handler
}
// Warnings (unknown tags, ASCII tags without NUL, ...) never make a read fail; drop them.
int HandleWarning(TIFF *, void *, const char *, const char *, va_list) {
    return 1;
}

}  // namespace

void TiffFile::Impl::WalkIfds() {
    uint8_t header[16];
    if (size < 8 || !Read(0, header, size < 16 ? 8 : 16))
        throw FileError(name, "not a TIFF file: shorter than a TIFF header");
    if (header[0] == 'I' && header[1] == 'I')
        bigEndian = false;
    else if (header[0] == 'M' && header[1] == 'M')
        bigEndian = true;
    else
        throw FileError(name, "not a TIFF file: bad byte-order mark");
    uint16_t magic = Load16(header + 2, bigEndian);
    if (magic == 43) {
        bigTiff = true;
        if (size < 16) throw FileError(name, "truncated: BigTIFF header ends past the file");
    } else if (magic != 42) {
        throw FileError(name, "not a TIFF file: version " + std::to_string(magic));
    }
    const uint64_t countBytes = bigTiff ? 8 : 2, entryBytes = bigTiff ? 20 : 12,
                   offsetBytes = bigTiff ? 8 : 4;
    uint64_t offset = bigTiff ? Load64(header + 8, bigEndian) : Load32(header + 4, bigEndian);
    // IFD entries of a sane file never overlap, so together they fit in the file.
    const uint64_t entryBudget = size / entryBytes + 4096;
    uint64_t entries = 0;
    std::unordered_set<uint64_t> seen;
    uint64_t hinted = 0;  // the furthest IFD offset asked for ahead of time
    while (offset != 0) {
        int page = int(ifdOffsets.size());
        if (!seen.insert(offset).second) break;  // IFD loop: the pages before it stand
        if (page >= kMaxPages)
            throw FileError(name, "more than " + std::to_string(kMaxPages) +
                                      " pages; the IFD chain is corrupt");
        uint8_t buf[8];
        if (!Read(offset, buf, countBytes))
            Fail(page, "truncated: IFD at offset " + std::to_string(offset) +
                           " lies past the end of the file (" + std::to_string(size) + " bytes)");
        uint64_t count = bigTiff ? Load64(buf, bigEndian) : Load16(buf, bigEndian);
        if (count == 0 || count > size / entryBytes ||
            offset + countBytes + count * entryBytes + offsetBytes > size)
            Fail(page, "truncated or corrupt: IFD at offset " + std::to_string(offset) + " with " +
                           std::to_string(count) + " entries does not fit in the file");
        entries += count;
        if (entries > entryBudget)
            throw FileError(name,
                            "the IFD chain holds more entries than the file has room for;"
                            " it is corrupt");
        ifdOffsets.push_back(offset);
        // On a cold file every IFD costs a device round trip (ImageJ-like writers put
        // each page's IFD next to its pixels, 0.5 MiB apart in a 512² u16 stack: a
        // 2048-page walk took as long as reading the whole gigabyte). When the IFDs so
        // far are evenly spaced, ask the kernel for the next 64 before they are needed.
        const size_t n = ifdOffsets.size();
        if (fd >= 0 && n >= 3 && ifdOffsets[n - 1] > ifdOffsets[n - 2] &&
            ifdOffsets[n - 1] - ifdOffsets[n - 2] == ifdOffsets[n - 2] - ifdOffsets[n - 3]) {
            const uint64_t stride = ifdOffsets[n - 1] - ifdOffsets[n - 2];
            for (uint64_t j = 1, o = offset + stride; j <= 64 && o < size; ++j, o += stride) {
                if (o <= hinted) continue;
                ::posix_fadvise(fd, off_t(o), 8192, POSIX_FADV_WILLNEED);
                hinted = o;
            }
        }
        Read(offset + countBytes + count * entryBytes, buf, offsetBytes);
        offset = bigTiff ? Load64(buf, bigEndian) : Load32(buf, bigEndian);
    }
    if (ifdOffsets.empty()) throw FileError(name, "TIFF file has no pages");
}

void TiffFile::Impl::LoadPage(int page) {
    if (page == currentPage) return;
    currentPage = -1;
    if (!TIFFSetSubDirectory(tif, ifdOffsets[size_t(page)]))
        FailLibtiff(page, "cannot read the page's directory");
    currentPage = page;
}

TiffPageInfo TiffFile::Impl::ReadInfo(int page) {
    LoadPage(page);
    TiffPageInfo info;
    uint32_t u32 = 0;
    uint16_t u16 = 0;
    float f = 0;
    if (TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &u32)) info.width = ClampToInt(u32);
    if (TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &u32)) info.height = ClampToInt(u32);
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &u16)) info.bitsPerSample = u16;
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &u16)) info.samplesPerPixel = u16;
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &u16)) info.sampleFormat = u16;
    if (TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &u16)) info.photometric = u16;
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &u16)) info.planarConfig = u16;
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &u16)) info.compression = u16;
    if (TIFFGetFieldDefaulted(tif, TIFFTAG_FILLORDER, &u16)) info.fillOrder = u16;
    if (TIFFGetField(tif, TIFFTAG_SUBFILETYPE, &u32)) info.subfileType = int(u32);
    if (TIFFGetField(tif, TIFFTAG_XRESOLUTION, &f)) info.xResolution = f;
    if (TIFFGetField(tif, TIFFTAG_YRESOLUTION, &f)) info.yResolution = f;
    if (TIFFGetField(tif, TIFFTAG_RESOLUTIONUNIT, &u16)) info.resolutionUnit = u16;
    char *text = nullptr;
    if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &text) && text) info.imageDescription = text;
    info.tiled = TIFFIsTiled(tif) != 0;
    if (info.tiled) {
        if (TIFFGetField(tif, TIFFTAG_TILEWIDTH, &u32)) info.tileWidth = ClampToInt(u32);
        if (TIFFGetField(tif, TIFFTAG_TILELENGTH, &u32)) info.tileHeight = ClampToInt(u32);
    } else {
        u32 = 0;
        TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &u32);
        info.rowsPerStrip = (u32 == 0 || u32 > uint32_t(info.height)) ? info.height : int(u32);
    }
    info.ifdOffset = ifdOffsets[size_t(page)];
    uint32_t chunks = info.tiled ? TIFFNumberOfTiles(tif) : TIFFNumberOfStrips(tif);
    // Offset arrays are bounded by the file (libtiff read them from it), so this is cheap.
    info.chunkOffsets.resize(chunks);
    info.chunkByteCounts.resize(chunks);
    for (uint32_t i = 0; i < chunks; ++i) {
        int err = 0;
        info.chunkOffsets[i] = TIFFGetStrileOffsetWithErr(tif, i, &err);
        info.chunkByteCounts[i] = TIFFGetStrileByteCountWithErr(tif, i, &err);
        if (err) FailLibtiff(page, "cannot read strip/tile offsets");
    }
    messages.clear();  // what libtiff said about optional tags does not matter
    return info;
}

// Refuses a page whose decoded size the file cannot justify (see tiff.h).
void TiffFile::Impl::CheckData(int page) const {
    const TiffPageInfo &p = pages[size_t(page)];
    auto fail = [&](const std::string &what) -> void {
        throw FileError(name, "page " + std::to_string(page) + ": " + what);
    };
    uint64_t plane = 0;
    if (p.width <= 0 || p.height <= 0) fail("image has no pixels");
    if (p.bitsPerSample != 8 && p.bitsPerSample != 16 && p.bitsPerSample != 32 &&
        p.bitsPerSample != 64)
        fail("unsupported bits per sample " + std::to_string(p.bitsPerSample) +
             " (8, 16, 32 or 64 are read)");
    if (p.samplesPerPixel < 1) fail("no samples per pixel");
    if (!CheckedProduct(uint64_t(p.width), uint64_t(p.height), uint64_t(p.samplesPerPixel),
                        uint64_t(p.bitsPerSample / 8), &plane))
        fail("image size overflows");
    if (p.tiled && (p.tileWidth <= 0 || p.tileHeight <= 0)) fail("tile size is zero");
    if (!p.tiled && p.rowsPerStrip <= 0) fail("rows per strip is zero");
    // The decoded chunks, each of its full size (tiles are decoded whole).
    const uint64_t planes = p.planarConfig == 2 ? uint64_t(p.samplesPerPixel) : 1;
    const uint64_t pixelBytes =
        uint64_t(p.bitsPerSample / 8) * (p.planarConfig == 2 ? 1 : uint64_t(p.samplesPerPixel));
    uint64_t chunkW = p.tiled ? uint64_t(p.tileWidth) : uint64_t(p.width);
    uint64_t chunkH = p.tiled ? uint64_t(p.tileHeight) : uint64_t(p.rowsPerStrip);
    uint64_t across = p.tiled ? (uint64_t(p.width) + chunkW - 1) / chunkW : 1;
    uint64_t down = (uint64_t(p.height) + chunkH - 1) / chunkH;
    uint64_t chunkBytes = 0, needed = 0;
    if (!CheckedProduct(chunkW, chunkH, pixelBytes, 1, &chunkBytes) || chunkBytes > kMaxChunkBytes)
        fail("a strip or tile is larger than " + std::to_string(kMaxChunkBytes >> 20) + " MiB");
    if (!CheckedProduct(across, down, planes, 1, &needed) || needed > p.chunkOffsets.size())
        fail("the file lists " + std::to_string(p.chunkOffsets.size()) + " strips/tiles, " +
             std::to_string(needed) + " are needed");
    uint64_t stored = 0;
    for (uint64_t i = 0; i < needed; ++i) {
        uint64_t off = p.chunkOffsets[i], n = p.chunkByteCounts[i];
        if (off > size || n > size - off)
            fail("truncated: strip/tile " + std::to_string(i) + " (" + std::to_string(n) +
                 " bytes at " + std::to_string(off) + ") ends past the end of the file (" +
                 std::to_string(size) + " bytes)");
        stored += n;
        if (p.compression == COMPRESSION_NONE) {
            // The last strip may be short: only its own rows must be there.
            uint64_t rows =
                p.tiled ? chunkH
                        : std::min<uint64_t>(chunkH, uint64_t(p.height) - (i % down) * chunkH);
            uint64_t want = chunkW * rows * pixelBytes;
            if (n < want)
                fail("strip/tile " + std::to_string(i) + " holds " + std::to_string(n) +
                     " bytes, the image needs " + std::to_string(want));
        }
    }
    if (p.compression != COMPRESSION_NONE) {
        uint64_t decoded = 0, bound = 0;
        CheckedProduct(chunkBytes, needed, 1, 1, &decoded);
        const uint64_t ratio = MaxCompressionRatio(p.compression);
        if (!CheckedProduct(stored, ratio, 1, 1, &bound)) bound = UINT64_MAX;
        bound += kCompressionSlackBytes;
        if (decoded > bound)
            fail("image of " + std::to_string(decoded) + " bytes cannot come from " +
                 std::to_string(stored) + " compressed bytes (more than " + std::to_string(ratio) +
                 ":1); the header is corrupt");
    }
}

uint64_t MaxCompressionRatio(int compression) {
    switch (compression) {
        case COMPRESSION_NONE:
            return 1;
        case COMPRESSION_PACKBITS:
            return 130;  // a 2-byte run expands to at most 128 bytes
        case COMPRESSION_ADOBE_DEFLATE:
        case COMPRESSION_DEFLATE:
            return 1100;  // deflate's limit is about 1032:1
        case COMPRESSION_LZW:
            return 3000;  // 12-bit codes of up to 4096 bytes: ~2730:1
        default:
            return 100000;  // ZSTD/LZMA runs can beat 10000:1; the hard caps still apply
    }
}

TiffFile::TiffFile(const std::string &path) : impl_(std::make_unique<Impl>()), name_(path) {
    impl_->name = path;
    impl_->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (impl_->fd < 0) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st;
    if (::fstat(impl_->fd, &st) != 0 || !S_ISREG(st.st_mode))
        throw FileError(path, "cannot open: not a regular file");
    impl_->size = uint64_t(st.st_size);
    Open();
}

TiffFile::TiffFile(const std::string &name, const uint8_t *data, size_t size)
    : impl_(std::make_unique<Impl>()), name_(name) {
    impl_->name = name;
    impl_->memory = data;
    impl_->size = size;
    Open();
}

TiffFile::~TiffFile() = default;

void TiffFile::Open() {
    InstallGlobalHandlers();
    Impl &m = *impl_;
    fileSize_ = m.size;
    m.caching = true;
    // The directories are small pieces all over the file: without this every miss also
    // reads 64 KiB ahead (128 MiB for a 2048-page 1 GiB stack); the walk asks for the
    // pages it needs itself (WalkIfds).
    if (m.fd >= 0) ::posix_fadvise(m.fd, 0, 0, POSIX_FADV_RANDOM);
    m.WalkIfds();

    TIFFOpenOptions *opts = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetMaxSingleMemAlloc(opts, kLibtiffMaxAlloc);
    TIFFOpenOptionsSetErrorHandlerExtR(opts, HandleError, &m);
    TIFFOpenOptionsSetWarningHandlerExtR(opts, HandleWarning, &m);
    // "m": no memory mapping of files (memory buffers are handed over by ClientMap).
    // "h": read only the header; we load directories ourselves by offset.
    m.tif = TIFFClientOpenExt(m.name.c_str(), m.memory ? "rh" : "rmh", &m, ClientRead, ClientWrite,
                              ClientSeek, ClientClose, ClientSize, ClientMap, ClientUnmap, opts);
    TIFFOpenOptionsFree(opts);
    if (!m.tif) m.FailLibtiff(-1, "cannot open as TIFF");
    m.pages.reserve(m.ifdOffsets.size());
    for (int i = 0; i < int(m.ifdOffsets.size()); ++i) m.pages.push_back(m.ReadInfo(i));
    m.caching = false;
    m.block = std::vector<uint8_t>();
    if (m.fd >= 0) ::posix_fadvise(m.fd, 0, 0, POSIX_FADV_NORMAL);
}

int TiffFile::PageCount() const {
    return int(impl_->pages.size());
}

const TiffPageInfo &TiffFile::Page(int page) const {
    if (page < 0 || page >= PageCount())
        throw FileError(name_, "page " + std::to_string(page) + " does not exist (" +
                                   std::to_string(PageCount()) + " pages)");
    return impl_->pages[size_t(page)];
}

bool TiffFile::BigEndian() const {
    return impl_->bigEndian;
}
bool TiffFile::InMemory() const {
    return impl_->memory != nullptr;
}
bool TiffFile::BigTiff() const {
    return impl_->bigTiff;
}

bool TiffFile::ReadBytes(uint64_t offset, void *dst, size_t n) const {
    return impl_->Read(offset, dst, n);
}

bool TiffFile::Tag(int page, uint32_t tag, TiffTag *out) const {
    const TiffPageInfo &p = Page(page);
    const Impl &m = *impl_;
    const bool big = m.bigEndian;
    const uint64_t countBytes = m.bigTiff ? 8 : 2, entryBytes = m.bigTiff ? 20 : 12,
                   inlineBytes = m.bigTiff ? 8 : 4;
    uint8_t buf[20];
    m.Read(p.ifdOffset, buf, countBytes);  // checked by WalkIfds
    uint64_t count = m.bigTiff ? Load64(buf, big) : Load16(buf, big);
    for (uint64_t i = 0; i < count; ++i) {
        uint64_t at = p.ifdOffset + countBytes + i * entryBytes;
        if (!m.Read(at, buf, entryBytes)) return false;
        if (Load16(buf, big) != tag) continue;
        uint16_t type = Load16(buf + 2, big);
        uint64_t n = m.bigTiff ? Load64(buf + 4, big) : Load32(buf + 4, big);
        int swapUnit = 1;
        int elem = TypeSize(type, &swapUnit);
        if (elem == 0)
            throw FileError(m.name, "page " + std::to_string(page) + ": tag " +
                                        std::to_string(tag) + " has unknown type " +
                                        std::to_string(type));
        uint64_t bytes;
        if (!CheckedProduct(n, uint64_t(elem), 1, 1, &bytes) || bytes > m.size)
            throw FileError(m.name, "page " + std::to_string(page) + ": tag " +
                                        std::to_string(tag) + " claims " + std::to_string(n) +
                                        " values, more than the file holds");
        out->type = type;
        out->count = n;
        out->bytes.resize(size_t(bytes));
        if (bytes == 0) {
            // A tag of no values: nothing to copy (and bytes.data() may be null).
        } else if (bytes <= inlineBytes) {
            std::memcpy(out->bytes.data(), buf + 4 + (m.bigTiff ? 8 : 4), size_t(bytes));
        } else {
            const uint8_t *field = buf + 4 + (m.bigTiff ? 8 : 4);
            uint64_t off = m.bigTiff ? Load64(field, big) : Load32(field, big);
            if (!m.Read(off, out->bytes.data(), size_t(bytes)))
                throw FileError(m.name, "truncated: page " + std::to_string(page) + ": tag " +
                                            std::to_string(tag) + " data ends past the file");
        }
        // Elements to host byte order.
        if (swapUnit > 1 && big != HostBigEndian())
            for (size_t k = 0; k + size_t(swapUnit) <= out->bytes.size(); k += size_t(swapUnit))
                std::reverse(out->bytes.begin() + ptrdiff_t(k),
                             out->bytes.begin() + ptrdiff_t(k) + swapUnit);
        return true;
    }
    return false;
}

bool TiffFile::TagBytes(int page, uint32_t tag, std::vector<uint8_t> *bytes) const {
    TiffTag t;
    if (!Tag(page, tag, &t)) return false;
    *bytes = std::move(t.bytes);
    return true;
}

void TiffFile::CheckPageData(int page) const {
    Page(page);
    impl_->CheckData(page);
}

void TiffFile::ReadPage(int page, void *dst, size_t dstBytes) const {
    const TiffPageInfo &p = Page(page);
    Impl &m = *impl_;
    m.CheckData(page);  // also validates bits, sizes and that the data lie in the file
    const size_t sampleBytes = size_t(p.bitsPerSample / 8);
    const size_t spp = size_t(p.samplesPerPixel);
    const size_t w = size_t(p.width), h = size_t(p.height);
    const size_t pixelBytes = sampleBytes * spp;
    if (dstBytes != w * h * pixelBytes)
        throw Error(m.name + ": page " + std::to_string(page) + ": ReadPage given " +
                    std::to_string(dstBytes) + " bytes, the page has " +
                    std::to_string(w * h * pixelBytes));

    std::lock_guard<std::mutex> lock(m.mutex);
    m.LoadPage(page);
    m.messages.clear();
    uint8_t *out = static_cast<uint8_t *>(dst);
    const bool separate = p.planarConfig == 2 && spp > 1;
    const size_t planes = separate ? spp : 1;
    const size_t chunkPixelBytes = separate ? sampleBytes : pixelBytes;
    std::vector<uint8_t> chunk;

    // Copies a decoded chunk (cw × rows pixels of chunkPixelBytes, rows of stride cw) to
    // the pixels (x0, y0)… of the page, for sample plane `plane` when separate.
    auto place = [&](const uint8_t *src, size_t cw, size_t x0, size_t y0, size_t rows, size_t cols,
                     size_t plane) {
        for (size_t r = 0; r < rows; ++r) {
            const uint8_t *s = src + r * cw * chunkPixelBytes;
            uint8_t *d = out + ((y0 + r) * w + x0) * pixelBytes;
            if (!separate) {
                std::memcpy(d, s, cols * pixelBytes);
            } else {
                d += plane * sampleBytes;
                for (size_t x = 0; x < cols; ++x)
                    std::memcpy(d + x * pixelBytes, s + x * sampleBytes, sampleBytes);
            }
        }
    };

    if (!p.tiled) {
        const size_t rps = size_t(p.rowsPerStrip);
        const size_t strips = (h + rps - 1) / rps;
        chunk.resize(rps * w * chunkPixelBytes);
        for (size_t plane = 0; plane < planes; ++plane)
            for (size_t s = 0; s < strips; ++s) {
                size_t y0 = s * rps, rows = std::min(rps, h - y0);
                size_t want = rows * w * chunkPixelBytes;
                uint32_t index = uint32_t(plane * strips + s);
                // Contiguous strips decode straight into dst.
                uint8_t *target = separate ? chunk.data() : out + y0 * w * pixelBytes;
                tmsize_t got = TIFFReadEncodedStrip(m.tif, index, target, tmsize_t(want));
                if (got != tmsize_t(want))
                    m.FailLibtiff(page, "cannot decode strip " + std::to_string(index));
                if (separate) place(chunk.data(), w, 0, y0, rows, w, plane);
            }
    } else {
        const size_t tw = size_t(p.tileWidth), th = size_t(p.tileHeight);
        const size_t tileBytes = tw * th * chunkPixelBytes;
        chunk.resize(tileBytes);
        for (size_t plane = 0; plane < planes; ++plane)
            for (size_t y0 = 0; y0 < h; y0 += th)
                for (size_t x0 = 0; x0 < w; x0 += tw) {
                    uint32_t index =
                        TIFFComputeTile(m.tif, uint32_t(x0), uint32_t(y0), 0, uint16_t(plane));
                    tmsize_t got =
                        TIFFReadEncodedTile(m.tif, index, chunk.data(), tmsize_t(tileBytes));
                    if (got != tmsize_t(tileBytes))
                        m.FailLibtiff(page, "cannot decode tile " + std::to_string(index));
                    place(chunk.data(), tw, x0, y0, std::min(th, h - y0), std::min(tw, w - x0),
                          plane);
                }
    }
}

}  // namespace fluoray
