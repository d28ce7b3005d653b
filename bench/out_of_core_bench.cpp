// Out-of-core frames (docs/out_of_core.md): a turntable of any data file rendered brick by
// brick under a memory budget, through the one frame path (DatasetProvider, RenderScene).
// Per frame: wall time, bytes of bricks read (voxels), bytes the process read from files
// (rchar of /proc/self/io: compressed chunks, headers), bricks read and found in the
// cache, the level read; then the peak RSS of the process, image size, volume size and
// threads. A multiresolution file is read at the level the level-of-detail rule picks for
// the view unless --level forces one.
//
//   out_of_core_bench FILE [--memory-mb N] [--size W] [--frames K] [--threads T] [--level L]
//   out_of_core_bench --generate 1024x1024x512 [...]   (a u16 TIFF stack in $TMPDIR)
//
// Without FILE it generates (and keeps) the stack it is given the size of, 512x512x256
// (128 MiB) by default.
#include <sys/resource.h>
#include <tiffio.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <fstream>

#include "api/dataset_provider.h"
#include "api/default_scene.h"
#include "core/parallel.h"
#include "render/brick_cache.h"
#include "render/scene_renderer.h"

using namespace fluoray;

namespace {

// A u16 stack of balls on a 64-voxel lattice over a ramp, uncompressed strips of 8 rows.
bool WriteStack(const std::string &path, glm::ivec3 n) {
    TIFF *tif =
        TIFFOpen(path.c_str(), n.x * size_t(n.y) * n.z * 2 > (size_t(1) << 31) ? "w8" : "w");
    if (!tif) return false;
    std::vector<uint16_t> row(static_cast<size_t>(n.x));
    for (int z = 0; z < n.z; ++z) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(n.x));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(n.y));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, 8u);
        for (int y = 0; y < n.y; ++y) {
            for (int x = 0; x < n.x; ++x) {
                const int fx = x % 64 - 32, fy = y % 64 - 32, fz = z % 64 - 32;
                const int r2 = fx * fx + fy * fy + fz * fz;
                row[size_t(x)] = uint16_t((r2 < 576 ? 3000 - 5 * r2 : 0) + 4 * (x % 97));
            }
            if (TIFFWriteScanline(tif, row.data(), uint32_t(y), 0) < 0) return false;
        }
        TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
    return true;
}

// Bytes this process has read from files so far (rchar of /proc/self/io), 0 if unknown.
uint64_t BytesReadFromFiles() {
    std::ifstream io("/proc/self/io");
    std::string key;
    uint64_t value = 0;
    while (io >> key >> value)
        if (key == "rchar:") return value;
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    std::string file;
    glm::ivec3 gen(512, 512, 256);
    double memoryMb = 32;
    int side = 512, frames = 8, threads = 0, level = -1;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> const char * { return i + 1 < argc ? argv[++i] : ""; };
        if (a == "--memory-mb")
            memoryMb = std::atof(next());
        else if (a == "--size")
            side = std::atoi(next());
        else if (a == "--frames")
            frames = std::max(1, std::atoi(next()));
        else if (a == "--threads")
            threads = std::atoi(next());
        else if (a == "--level")
            level = std::atoi(next());
        else if (a == "--generate") {
            if (std::sscanf(next(), "%dx%dx%d", &gen.x, &gen.y, &gen.z) != 3) {
                std::fprintf(stderr, "--generate WxHxD\n");
                return 2;
            }
        } else
            file = a;
    }
    if (file.empty()) {
        const auto dir = std::filesystem::temp_directory_path();
        file = (dir / ("fluoray-ooc-bench-" + std::to_string(gen.x) + "x" + std::to_string(gen.y) +
                       "x" + std::to_string(gen.z) + ".tif"))
                   .string();
        if (!std::filesystem::exists(file)) {
            std::printf("writing %s\n", file.c_str());
            if (!WriteStack(file, gen)) {
                std::fprintf(stderr, "cannot write %s\n", file.c_str());
                return 1;
            }
        }
    }
    SetThreadCount(threads);
    RenderOptions options;
    options.memoryBudgetBytes = uint64_t(memoryMb * 1048576.0);
    try {
        ReadOptions read;
        read.level = level;
        DatasetProvider provider(read, options.memoryBudgetBytes);
        const DatasetInfo info = provider.Info(file);
        Scene scene = DefaultScene({file}, {info});
        scene.width = scene.height = side;
        std::printf(
            "%s: %dx%dx%d %s, %d channel(s), %.0f MiB per channel; budget %.0f MiB; "
            "image %dx%d; %d threads\n",
            file.c_str(), info.size.x, info.size.y, info.size.z, VoxelTypeName(info.type),
            info.channels,
            double(info.size.x) * info.size.y * info.size.z * VoxelBytes(info.type) / 1048576.0,
            memoryMb, side, side, ThreadCount());
        std::printf(
            "frame  azimuth  ms       MiB bricks  MiB files  bricks read  cache hits  level\n");
        BrickCacheStats last;
        for (int f = 0; f < frames; ++f) {
            scene.camera.settings.angles.azimuth = 360.0 * f / frames;
            scene.camera.settings.angles.elevation = 20.0;
            const uint64_t files0 = BytesReadFromFiles();
            const auto t0 = std::chrono::steady_clock::now();
            RenderScene(scene, provider, options);
            const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            const BrickCacheStats st =
                provider.brickCache ? provider.brickCache->Stats() : BrickCacheStats{};
            const int shown = level >= 0 ? level : provider.LevelOf(file);
            std::printf("%5d  %7.1f  %7.0f  %10.1f  %9.1f  %11llu  %10llu  %s\n", f,
                        scene.camera.settings.angles.azimuth, ms,
                        (st.bytesRead - last.bytesRead) / 1048576.0,
                        (BytesReadFromFiles() - files0) / 1048576.0,
                        (unsigned long long)(st.reads - last.reads),
                        (unsigned long long)(st.hits - last.hits),
                        shown >= 0 ? std::to_string(shown).c_str() : "-");
            last = st;
        }
        struct rusage ru {};
        getrusage(RUSAGE_SELF, &ru);
        std::printf("peak RSS %.0f MiB; brick cache peak %.1f MiB of %.0f MiB; range passes %llu\n",
                    ru.ru_maxrss / 1024.0, last.peakBytes / 1048576.0, last.budgetBytes / 1048576.0,
                    (unsigned long long)last.rangePasses);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "out_of_core_bench: %s\n", e.what());
        return 1;
    }
    return 0;
}
