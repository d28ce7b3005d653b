// Out-of-core rendering through the CLI (docs/out_of_core.md): a generated volume four
// times the memory budget renders with `--memory-mb` within the budget plus the
// framebuffers plus 100 MB of peak RSS, and equals the in-memory render bit for bit.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tiffio.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "io/image_io.h"

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLUORAY_OOC_SANITIZED 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define FLUORAY_OOC_SANITIZED 1
#endif

using namespace fluoray;

namespace {

// Runs fluoray with `args` (no shell); returns the exit status and the child's peak RSS.
int RunMeasured(const std::vector<std::string> &args, long *maxRssKb) {
    std::vector<char *> argv;
    std::string bin = FLUORAY_BINARY;
    argv.push_back(bin.data());
    std::vector<std::string> copy = args;
    for (std::string &a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    pid_t pid = fork();
    if (pid == 0) {
        execv(bin.c_str(), argv.data());
        _exit(127);
    }
    int status = 0;
    struct rusage ru {};
    if (wait4(pid, &status, 0, &ru) != pid) return -1;
    *maxRssKb = ru.ru_maxrss;  // kilobytes on Linux
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A u16 stack of structure (a lattice of soft balls over a ramp), uncompressed strips.
void WriteStack(const std::string &path, int n, int nz) {
    TIFF *tif = TIFFOpen(path.c_str(), "w");
    ASSERT_TRUE(tif);
    std::vector<uint16_t> row(static_cast<size_t>(n));
    for (int z = 0; z < nz; ++z) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(n));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(n));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, 8u);
        for (int y = 0; y < n; ++y) {
            for (int x = 0; x < n; ++x) {
                const int fx = x % 64 - 32, fy = y % 64 - 32, fz = z % 64 - 32;
                const int r2 = fx * fx + fy * fy + fz * fz;  // a ball of radius 24 per cell
                row[size_t(x)] = uint16_t((r2 < 576 ? 3000 - 5 * r2 : 0) + 4 * (x % 97));
            }
            ASSERT_GE(TIFFWriteScanline(tif, row.data(), uint32_t(y), 0), 0);
        }
        TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
}

}  // namespace

TEST(OutOfCore, FourTimesTheBudgetWithinBudgetAndEqualToInMemory) {
#ifdef FLUORAY_OOC_SANITIZED
    // ASan's shadow memory and quarantine are not the program's: equality only, smaller.
    const int n = 256, nz = 128, budgetMb = 4;
#else
    const int n = 512, nz = 256, budgetMb = 32;  // 128 MiB of voxels, four times the budget
#endif
    const auto dir =
        std::filesystem::temp_directory_path() / ("fluoray-ooc-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const std::string stack = (dir / "big.tif").string();
    WriteStack(stack, n, nz);
    if (HasFatalFailure()) return;
    const std::string bricked = (dir / "bricked.tif").string(),
                      whole = (dir / "whole.tif").string();
    const std::vector<std::string> common = {"--size",        "64x64", "--azimuth", "30",
                                             "--elevation",   "20",    "--bits",    "32",
                                             "--sample-rate", "1"};
    auto args = [&](const std::string &out, const std::string &mb) {
        std::vector<std::string> a = {"render", stack, "-o", out, "--memory-mb", mb};
        a.insert(a.end(), common.begin(), common.end());
        return a;
    };
    long rssBricked = 0, rssWhole = 0;
    ASSERT_EQ(RunMeasured(args(bricked, std::to_string(budgetMb)), &rssBricked), 0);
    ASSERT_EQ(RunMeasured(args(whole, "0"), &rssWhole), 0);
    const Image a = ReadImage(bricked), b = ReadImage(whole);
    ASSERT_EQ(a.rgba.size(), b.rgba.size());
    size_t lit = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i) {
        ASSERT_EQ(a.rgba[i], b.rgba[i]) << "component " << i;
        lit += a.rgba[i] > 0.0f;
    }
    EXPECT_GT(lit, a.rgba.size() / 4);  // the image shows the volume
    const double volumeMb = double(n) * n * nz * 2 / 1048576.0;
    EXPECT_GE(volumeMb, 4.0 * budgetMb);
#ifndef FLUORAY_OOC_SANITIZED
    // Framebuffers of a 64x64 view are well under 1 MiB; the bound is budget + 100 MB.
    EXPECT_LE(rssBricked / 1024.0, budgetMb + 100.0)
        << "bricked peak RSS " << rssBricked / 1024 << " MiB, in memory " << rssWhole / 1024;
    EXPECT_GT(rssWhole / 1024.0, volumeMb);  // the in-memory render held the volume
#endif
    // A movie of the same file: two frames, through the movie provider, within budget.
    long rssMovie = 0;
    ASSERT_EQ(RunMeasured({"movie", stack, "-o", (dir / "m_%02d.png").string(), "--rotate", "y:90",
                           "--frames", "2", "--size", "32x32", "--memory-mb",
                           std::to_string(budgetMb), "--sample-rate", "1"},
                          &rssMovie),
              0);
    EXPECT_TRUE(std::filesystem::exists(dir / "m_01.png"));
#ifndef FLUORAY_OOC_SANITIZED
    EXPECT_LE(rssMovie / 1024.0, budgetMb + 100.0)
        << "movie peak RSS " << rssMovie / 1024 << " MiB";
#endif
    std::printf(
        "peak RSS: movie %ld MiB; bricked %ld MiB (budget %d MiB), in memory %ld MiB; volume %.0f "
        "MiB\n",
        rssMovie / 1024, rssBricked / 1024, budgetMb, rssWhole / 1024, volumeMb);
    std::filesystem::remove_all(dir);
}
