// Read speed of a large uncompressed NRRD and TIFF stack (default 1 GiB each: 512 x 512
// x 2048 u16) against the disk's sequential read speed measured in the same run: plain
// read() of the same file in 8 MiB pieces, the way cat or dd read it.
//
// Before every timed read the page cache is dropped (echo 3 > /proc/sys/vm/drop_caches,
// needs root); when that is refused everything runs warm and the label says so.
// The Vs rows give the reader's speed as a share of the disk's: each iteration reads the
// file with read() and then with fluoray's reader, back to back, so that both see the same
// machine load (other builds share the cores); counters disk_GBps and read_GBps
// are the medians over the iterations and ratio the median of the per-iteration ratios.
// FLUORAY_BENCH_MIB changes the size; the files live in FLUORAY_BENCH_DIR (default
// /tmp) and are removed at exit.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "io/format.h"
#include "io/nrrd.h"
#include "io/tiff.h"

namespace {

constexpr int kNx = 512, kNy = 512;

void Slice(int z, std::vector<uint16_t> *slice) {
    slice->resize(size_t(kNx) * kNy);
    for (size_t i = 0; i < slice->size(); ++i) (*slice)[i] = uint16_t(i * 7 + size_t(z) * 13);
}

void Put(std::ofstream &f, uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) f.put(char(v >> (8 * i)));
}

struct BenchFiles {
    std::string nrrd, tiff;
    size_t bytes = 0;
    int nz = 0;
    BenchFiles() {
        const char *mib = std::getenv("FLUORAY_BENCH_MIB");
        const char *dir = std::getenv("FLUORAY_BENCH_DIR");
        nz = std::max(1, (mib ? std::atoi(mib) : 1024) * 2);  // 512·512·2 bytes = 0.5 MiB per slice
        std::string stem =
            std::string(dir ? dir : "/tmp") + "/fluoray-read-bench-" + std::to_string(getpid());
        nrrd = stem + ".nrrd", tiff = stem + ".tif";
        bytes = size_t(kNx) * kNy * 2 * size_t(nz);
        std::vector<uint16_t> slice;
        {
            std::ofstream f(nrrd, std::ios::binary);
            f << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: " << kNx << " " << kNy << " " << nz
              << "\nendian: little\nencoding: raw\nspacings: 0.2 0.2 0.5\n\n";
            for (int z = 0; z < nz; ++z) {
                Slice(z, &slice);
                f.write(reinterpret_cast<const char *>(slice.data()),
                        std::streamsize(slice.size() * 2));
            }
        }
        // A plain little-endian multipage TIFF, one strip per page, each page's IFD
        // (9 entries) right before its pixels, as ImageJ-like writers lay them out.
        {
            std::ofstream f(tiff, std::ios::binary);
            f.write("II*\0", 4);
            Put(f, 8, 4);
            const uint32_t ifdBytes = 2 + 9 * 12 + 4, pageBytes = uint32_t(kNx) * kNy * 2;
            uint32_t pos = 8;
            for (int z = 0; z < nz; ++z) {
                const uint32_t pixels = pos + ifdBytes;
                const uint32_t next = z + 1 < nz ? pixels + pageBytes : 0;
                Put(f, 9, 2);
                auto entry = [&](uint16_t tag, uint16_t type, uint32_t value) {
                    Put(f, tag, 2), Put(f, type, 2), Put(f, 1, 4), Put(f, value, 4);
                };
                entry(256, 4, kNx);        // ImageWidth
                entry(257, 4, kNy);        // ImageLength
                entry(258, 3, 16);         // BitsPerSample
                entry(259, 3, 1);          // Compression: none
                entry(262, 3, 1);          // Photometric: min is black
                entry(273, 4, pixels);     // StripOffsets
                entry(277, 3, 1);          // SamplesPerPixel
                entry(278, 4, kNy);        // RowsPerStrip
                entry(279, 4, pageBytes);  // StripByteCounts
                Put(f, next, 4);
                Slice(z, &slice);
                f.write(reinterpret_cast<const char *>(slice.data()), std::streamsize(pageBytes));
                pos = pixels + pageBytes;
            }
        }
    }
    ~BenchFiles() {
        std::remove(nrrd.c_str());
        std::remove(tiff.c_str());
    }
};

BenchFiles &Files() {
    static BenchFiles f;
    return f;
}

// Drops the page cache; false when not allowed.
bool DropCaches() {
    sync();
    FILE *f = std::fopen("/proc/sys/vm/drop_caches", "w");
    if (!f) return false;
    bool ok = std::fputs("3\n", f) >= 0;
    return std::fclose(f) == 0 && ok;
}

const char *CacheLabel(bool cold) {
    return cold ? "cold cache (drop_caches)" : "warm cache (drop_caches refused)";
}

void Prepare(benchmark::State &state) {
    state.PauseTiming();
    state.SetLabel(CacheLabel(DropCaches()));
    state.ResumeTiming();
}

void PlainRead(const std::string &path) {
    static std::vector<char> buf(size_t(8) << 20);
    int fd = ::open(path.c_str(), O_RDONLY);
    size_t total = 0;
    ssize_t n;
    while ((n = ::read(fd, buf.data(), buf.size())) > 0) total += size_t(n);
    ::close(fd);
    benchmark::DoNotOptimize(total);
}

void Read(const std::string &path, bool tiff) {
    fluoray::Dataset d = tiff ? fluoray::ReadTiffStack(path) : fluoray::ReadNrrd(path);
    benchmark::DoNotOptimize(d.volumes[0].bytes.data());
}

void BM_DiskSequentialRead(benchmark::State &state) {
    BenchFiles &bf = Files();
    for (auto _ : state) {
        Prepare(state);
        PlainRead(bf.nrrd);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bf.bytes));
}

void BM_ReadNrrd(benchmark::State &state) {
    BenchFiles &bf = Files();
    for (auto _ : state) {
        Prepare(state);
        Read(bf.nrrd, false);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bf.bytes));
}

void BM_ReadTiffStack(benchmark::State &state) {
    BenchFiles &bf = Files();
    for (auto _ : state) {
        Prepare(state);
        Read(bf.tiff, true);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bf.bytes));
}

double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

// Paired rounds: read() then the reader, each from a cold cache; the iteration time is
// the reader's.
void ReadVsDisk(benchmark::State &state, bool tiff) {
    BenchFiles &bf = Files();
    const std::string &path = tiff ? bf.tiff : bf.nrrd;
    using Clock = std::chrono::steady_clock;
    std::vector<double> disk, read, ratio;
    bool cold = true;
    for (auto _ : state) {
        cold = DropCaches() && cold;
        auto t0 = Clock::now();
        PlainRead(path);
        double d = std::chrono::duration<double>(Clock::now() - t0).count();
        cold = DropCaches() && cold;
        t0 = Clock::now();
        Read(path, tiff);
        double r = std::chrono::duration<double>(Clock::now() - t0).count();
        state.SetIterationTime(r);
        disk.push_back(double(bf.bytes) / d * 1e-9);
        read.push_back(double(bf.bytes) / r * 1e-9);
        ratio.push_back(d / r);
    }
    state.counters["disk_GBps"] = Median(disk);
    state.counters["read_GBps"] = Median(read);
    state.counters["ratio"] = Median(ratio);
    state.SetLabel(CacheLabel(cold));
}

void BM_NrrdVsDisk(benchmark::State &state) {
    ReadVsDisk(state, false);
}
void BM_TiffStackVsDisk(benchmark::State &state) {
    ReadVsDisk(state, true);
}

BENCHMARK(BM_DiskSequentialRead)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ReadNrrd)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ReadTiffStack)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_NrrdVsDisk)->Unit(benchmark::kMillisecond)->Iterations(5)->UseManualTime();
BENCHMARK(BM_TiffStackVsDisk)->Unit(benchmark::kMillisecond)->Iterations(5)->UseManualTime();

}  // namespace

BENCHMARK_MAIN();
