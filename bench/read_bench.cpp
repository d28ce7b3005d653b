// Read speed of a large uncompressed NRRD (default 1 GiB: 512 x 512 x 2048 u16) against
// the disk's sequential read speed measured in the same run: plain read() of the same
// file in 8 MiB pieces. Before every iteration of both the page cache is dropped
// (echo 3 > /proc/sys/vm/drop_caches, needs root); when that is refused both run warm
// and the label says so. FLUORAY_BENCH_MIB changes the size; the file lives in
// FLUORAY_BENCH_DIR (default /tmp) and is removed at exit.
#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "io/format.h"
#include "io/nrrd.h"

namespace {

struct BenchFile {
    std::string path;
    size_t bytes = 0;
    int nz = 0;
    BenchFile() {
        const char *mib = std::getenv("FLUORAY_BENCH_MIB");
        const char *dir = std::getenv("FLUORAY_BENCH_DIR");
        nz = std::max(1, (mib ? std::atoi(mib) : 1024) * 2);  // 512·512·2 bytes = 0.5 MiB per slice
        path = std::string(dir ? dir : "/tmp") + "/fluoray-read-bench-" + std::to_string(getpid()) +
               ".nrrd";
        std::ofstream f(path, std::ios::binary);
        f << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 512 512 " << nz
          << "\nendian: little\nencoding: raw\nspacings: 0.2 0.2 0.5\n\n";
        std::vector<uint16_t> slice(512 * 512);
        for (int z = 0; z < nz; ++z) {
            for (size_t i = 0; i < slice.size(); ++i) slice[i] = uint16_t(i * 7 + size_t(z) * 13);
            f.write(reinterpret_cast<const char *>(slice.data()),
                    std::streamsize(slice.size() * 2));
        }
        f.close();
        bytes = size_t(512) * 512 * 2 * size_t(nz);
    }
    ~BenchFile() { std::remove(path.c_str()); }
};

BenchFile &File() {
    static BenchFile f;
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

void Prepare(benchmark::State &state) {
    state.PauseTiming();
    bool cold = DropCaches();
    state.SetLabel(cold ? "cold cache (drop_caches)" : "warm cache (drop_caches refused)");
    state.ResumeTiming();
}

void BM_DiskSequentialRead(benchmark::State &state) {
    BenchFile &bf = File();
    std::vector<char> buf(size_t(8) << 20);
    for (auto _ : state) {
        Prepare(state);
        int fd = ::open(bf.path.c_str(), O_RDONLY);
        size_t total = 0;
        ssize_t n;
        while ((n = ::read(fd, buf.data(), buf.size())) > 0) total += size_t(n);
        ::close(fd);
        benchmark::DoNotOptimize(total);
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bf.bytes));
}

void BM_ReadNrrd(benchmark::State &state) {
    BenchFile &bf = File();
    for (auto _ : state) {
        Prepare(state);
        fluoray::Dataset d = fluoray::ReadNrrd(bf.path);
        benchmark::DoNotOptimize(d.volumes[0].bytes.data());
    }
    state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bf.bytes));
}

BENCHMARK(BM_DiskSequentialRead)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();
BENCHMARK(BM_ReadNrrd)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
