// write_bench_volume OUT.nrrd [WxHxD]: the benchmark volume of bench/bench_volume.h
// (512x512x128 by default, seed 1) as a raw u16 NRRD, for benchmarks that run the
// fluoray executable on a file (bench/serve_load.py).
#include <cstdio>
#include <fstream>

#include "bench/bench_volume.h"

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: write_bench_volume OUT.nrrd [WxHxD]\n");
        return 2;
    }
    glm::ivec3 size(512, 512, 128);
    if (argc > 2 && std::sscanf(argv[2], "%dx%dx%d", &size.x, &size.y, &size.z) != 3) {
        std::fprintf(stderr, "write_bench_volume: size must be WxHxD\n");
        return 2;
    }
    fluoray::Volume v = fluoray::MakeBenchVolume(size);
    std::ofstream out(argv[1], std::ios::binary);
    out << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: " << size.x << " " << size.y << " "
        << size.z << "\nspacings: 1 1 1\nendian: little\nencoding: raw\n\n";
    out.write(reinterpret_cast<const char *>(v.bytes.data()), std::streamsize(v.bytes.size()));
    if (!out) {
        std::fprintf(stderr, "write_bench_volume: cannot write %s\n", argv[1]);
        return 1;
    }
    std::printf("wrote %s (%dx%dx%d u16, max %g)\n", argv[1], size.x, size.y, size.z, v.dataMax);
    return 0;
}
