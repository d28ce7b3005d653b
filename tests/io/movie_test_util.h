// Helpers for the movie, frame-cache and lazy-dataset tests (and bench/movie_bench.cpp):
// a temporary folder, and time series of the phantom written as uncompressed ImageJ
// hyperstacks with libtiff (one file per time point, or one 4D file).
#pragma once

#include <tiffio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "core/phantom.h"

namespace fluoray::movietest {

class TempFolder {
  public:
    TempFolder() {
        std::string pattern = (std::filesystem::temp_directory_path() / "fluoray-movie-XXXXXX");
        std::vector<char> buf(pattern.begin(), pattern.end());
        buf.push_back('\0');
        if (!mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
        path_ = buf.data();
    }
    ~TempFolder() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    std::string operator/(const std::string &name) const { return (path_ / name).string(); }
    std::string Path() const { return path_.string(); }

  private:
    std::filesystem::path path_;
};

// Writes volumes[t·nc + c] (all one size and type, u8 or u16) as an uncompressed ImageJ
// hyperstack: pages C-fastest, then Z, then T. maxValue > 0 adds ImageJ's max=.
inline void WriteHyperstack(const std::string &path, const std::vector<const Volume *> &volumes,
                            int nc, int nt, double maxValue = 0.0) {
    const Volume &v0 = *volumes.at(0);
    const int nz = v0.size.z;
    std::string desc = "ImageJ=1.54f\nimages=" + std::to_string(nc * nz * nt) +
                       "\nchannels=" + std::to_string(nc) + "\nslices=" + std::to_string(nz) +
                       "\nframes=" + std::to_string(nt) + "\nhyperstack=true\n";
    if (maxValue > 0.0) desc += "min=0.0\nmax=" + std::to_string(maxValue) + "\n";
    TIFF *tif = TIFFOpen(path.c_str(), "w");
    if (!tif) throw std::runtime_error("cannot write " + path);
    const int bits = v0.type == VoxelType::U8 ? 8 : 16;
    const size_t row = size_t(v0.size.x) * size_t(bits / 8);
    for (int t = 0; t < nt; ++t)
        for (int z = 0; z < nz; ++z)
            for (int c = 0; c < nc; ++c) {
                const Volume &v = *volumes.at(size_t(t * nc + c));
                TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(v.size.x));
                TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(v.size.y));
                TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, bits);
                TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
                TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
                TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
                TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
                TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(v.size.y));
                if (t == 0 && z == 0 && c == 0)
                    TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, desc.c_str());
                const auto *plane = reinterpret_cast<const uint8_t *>(v.bytes.data()) +
                                    size_t(z) * row * size_t(v.size.y);
                for (int y = 0; y < v.size.y; ++y)
                    if (TIFFWriteScanline(tif, const_cast<uint8_t *>(plane + size_t(y) * row),
                                          uint32_t(y), 0) < 0)
                        throw std::runtime_error("cannot write " + path);
                TIFFWriteDirectory(tif);
            }
    TIFFClose(tif);
}

// Time point t of a bleaching phantom: a new seed per time point (things move), the
// signal scaled by bleach(t) = 1 − 0.02·t (never below 0.2).
inline Dataset BleachingPhantom(glm::ivec3 size, int channels, int t,
                                VoxelType type = VoxelType::U16) {
    PhantomSettings ps;
    ps.size = size;
    ps.channels = channels;
    ps.type = type;
    ps.seed = uint32_t(100 + t);
    ps.nuclei = 4;
    ps.filaments = 5;
    ps.spots = 20;
    Dataset d = MakePhantom(ps);
    const float bleach = std::max(0.2f, 1.0f - 0.02f * float(t));
    for (Volume &v : d.volumes) {
        for (int z = 0; z < v.size.z; ++z)
            for (int y = 0; y < v.size.y; ++y)
                for (int x = 0; x < v.size.x; ++x)
                    v.SetValue(x, y, z, std::round(v.Value(x, y, z) * bleach));
        v.ComputeRange();
    }
    return d;
}

// A series folder/NAME_T00.tif ... (one file per time point, all channels in each);
// returns the paths.
inline std::vector<std::string> WriteSeries(const std::string &folder, const std::string &name,
                                            glm::ivec3 size, int channels, int frames,
                                            double maxValue = 0.0) {
    std::vector<std::string> paths;
    for (int t = 0; t < frames; ++t) {
        Dataset d = BleachingPhantom(size, channels, t);
        std::vector<const Volume *> vols;
        for (const Volume &v : d.volumes) vols.push_back(&v);
        char file[64];
        std::snprintf(file, sizeof file, "%s_T%02d.tif", name.c_str(), t);
        paths.push_back(folder + "/" + file);
        WriteHyperstack(paths.back(), vols, channels, 1, maxValue);
    }
    return paths;
}

}  // namespace fluoray::movietest
