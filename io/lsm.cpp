#include "io/lsm.h"

#include <cmath>
#include <cstring>

#include "core/error.h"
#include "io/decompress.h"
#include "io/file_bytes.h"
#include "io/plane_copy.h"
#include "io/samples.h"

namespace fluoray {

namespace {
constexpr uint32_t kCzLsmInfo = 34412;
}

bool IsLsm(const TiffFile &file) {
    std::vector<uint8_t> bytes;
    return file.PageCount() > 0 && file.TagBytes(0, kCzLsmInfo, &bytes);
}

Dataset ReadLsm(const std::string &path, const ReadOptions &options) {
    TiffFile file(path);
    std::vector<uint8_t> tag;
    if (file.PageCount() < 1 || !file.TagBytes(0, kCzLsmInfo, &tag))
        throw FileError(path, "no CZ_LSMINFO tag (34412): not an LSM file");

    // Step 1: CZ_LSMINFO (little endian, fixed offsets).
    ByteView info(path, tag.data(), tag.size());
    uint32_t magic = info.U32(0, "CZ_LSMINFO");
    if (magic != 0x00300494C && magic != 0x00400494C)
        throw FileError(path, "CZ_LSMINFO has bad magic " + std::to_string(magic));
    const int32_t nx = info.I32(8, "CZ_LSMINFO"), ny = info.I32(12, "CZ_LSMINFO"),
                  nz = info.I32(16, "CZ_LSMINFO"), nc = info.I32(20, "CZ_LSMINFO"),
                  nt = info.I32(24, "CZ_LSMINFO");
    const double voxel[3] = {info.F64(40, "CZ_LSMINFO"), info.F64(48, "CZ_LSMINFO"),
                             info.F64(56, "CZ_LSMINFO")};
    const uint32_t colorsOffset = tag.size() >= 112 ? info.U32(108, "CZ_LSMINFO") : 0;
    if (nx <= 0 || ny <= 0 || nz <= 0 || nc <= 0 || nt <= 0 || nc > 1024)
        throw FileError(path, "CZ_LSMINFO: bad dimensions " + std::to_string(nx) + "x" +
                                  std::to_string(ny) + "x" + std::to_string(nz) + ", " +
                                  std::to_string(nc) + " channels, " + std::to_string(nt) +
                                  " time points");

    // Step 2: the image pages (thumbnails skipped), T outer, Z inner.
    std::vector<int> pages;
    for (int p = 0; p < file.PageCount(); ++p)
        if ((file.Page(p).subfileType & 1) == 0) pages.push_back(p);
    const int64_t need = int64_t(nz) * int64_t(nt);
    if (int64_t(pages.size()) < need)
        throw FileError(path, "truncated: CZ_LSMINFO says " + std::to_string(need) +
                                  " image pages, the file has " + std::to_string(pages.size()));
    const TiffPageInfo &p0 = file.Page(pages[0]);
    if (p0.width != nx || p0.height != ny || p0.samplesPerPixel != nc)
        throw FileError(path, "first image page (" + std::to_string(p0.width) + "x" +
                                  std::to_string(p0.height) + ", " +
                                  std::to_string(p0.samplesPerPixel) +
                                  " samples) disagrees with CZ_LSMINFO");
    const SampleType type = TiffSampleType(file, pages[0]);
    for (int64_t i = 0; i < need; ++i) file.CheckPageData(pages[size_t(i)]);

    Dataset dataset;
    DatasetInfo &di = dataset.info;
    di.path = path;
    di.format = "lsm";
    for (int a = 0; a < 3; ++a)
        if (voxel[a] > 0.0 && std::isfinite(voxel[a])) {
            di.spacing[a] = voxel[a] * 1e6;  // metres → microns
            di.spacingFromFile = true;
        }
    AllocateDataset(path, glm::ivec3(nx, ny, nz), nc, nt, type, MaxInflatedBytes(file.FileSize()),
                    &dataset);
    // The planes: straight from the file when stored as the volumes hold them (channels as
    // separate sample planes, uncompressed; io/span_reader.h), else decoded page by page.
    std::vector<FileSpan> spans;
    bool direct = true;
    const uint64_t planeBytes = uint64_t(nx) * uint64_t(ny) * VoxelBytes(StorageType(type));
    for (int t = 0; direct && t < nt; ++t)
        for (int z = 0; direct && z < nz; ++z) {
            int page = pages[size_t(t) * size_t(nz) + size_t(z)];
            direct = file.Page(page).samplesPerPixel == nc && TiffSampleType(file, page) == type;
            for (int c = 0; direct && c < nc; ++c)
                direct = AppendPageSpans(file, page, c, size_t(t) * size_t(nc) + size_t(c),
                                         uint64_t(z) * planeBytes, &spans);
        }
    if (direct) ReadSpans(path, spans, &dataset);
    std::vector<uint8_t> scratch;
    for (int t = 0; !direct && t < nt; ++t)
        for (int z = 0; z < nz; ++z) {
            int page = pages[size_t(t) * size_t(nz) + size_t(z)];
            const TiffPageInfo &pi = file.Page(page);
            if (pi.samplesPerPixel != nc || TiffSampleType(file, page) != type)
                throw FileError(path, "page " + std::to_string(page) + " differs from the first");
            DecodeTiffPage(file, page, &scratch);
            for (int c = 0; c < nc; ++c)
                CopyPageSample(file, page, scratch, c, &dataset.At(c, t), z);
        }

    // Step 3: channel colours and names (optional; a bad block is ignored, not fatal).
    di.channelInfo.resize(size_t(nc));
    uint8_t head[24];
    if (colorsOffset > 0 && file.ReadBytes(colorsOffset, head, sizeof head)) {
        ByteView h(path, head, sizeof head);
        uint32_t size = h.U32(0, ""), ncolors = h.U32(4, ""), nnames = h.U32(8, ""),
                 coff = h.U32(12, ""), noff = h.U32(16, "");
        if (size <= (1u << 20) && ncolors <= 1024) {
            std::vector<uint8_t> block(size);
            if (file.ReadBytes(colorsOffset, block.data(), block.size())) {
                ByteView b(path, block.data(), block.size());
                for (uint32_t c = 0; c < ncolors && c < uint32_t(nc); ++c) {
                    if (uint64_t(coff) + 4 * c + 4 > size) break;
                    const uint8_t *rgb = b.Bytes(coff + 4 * c, 4, "channel colour");
                    di.channelInfo[c].color = glm::vec3(rgb[0], rgb[1], rgb[2]) / 255.0f;
                    di.channelInfo[c].hasColor = true;
                }
                // Names: each a u32 length, then the name (NUL included).
                uint64_t pos = noff;
                for (uint32_t c = 0; c < nnames && c < uint32_t(nc) && pos + 4 <= size; ++c) {
                    uint32_t n = b.U32(pos, "channel name");
                    if (n == 0 || pos + 4 + n > size) break;
                    std::string name = b.String(pos + 4, n, "channel name");
                    name.resize(std::strlen(name.c_str()));
                    di.channelInfo[c].name = name;
                    pos += 4 + n;
                }
            }
        }
    }
    di.extra.emplace_back("lsm pages", std::to_string(file.PageCount()));
    di.extra.emplace_back("lsm thumbnails", std::to_string(file.PageCount() - int(pages.size())));
    FinishDataset(&dataset, options, !direct);
    return dataset;
}

}  // namespace fluoray
