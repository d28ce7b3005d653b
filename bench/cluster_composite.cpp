// cluster_composite: what `mpirun -np N fluoray render` costs per rank (docs/cluster.md).
//   mpirun -np N build/cluster_composite composite [SIZES] [REPS]
//   mpirun -np N build/cluster_composite memory [VOLUME] [FILE]
//   mpirun -np N build/cluster_composite march [IMAGE] [REPS] [THREADS]
//     SIZES  image sizes, square, comma-separated (default 256,512,1024,2048)
//     REPS   composites timed per size (default 5; the median is kept)
//     VOLUME WxHxD of the u16 TIFF the memory part writes and renders (default 256x256x256)
// (two runs, so that the peak RSS of the memory part is its own)
// 1. Compositing: every rank holds a full image of random premultiplied RGBA (a third of
//    the pixels empty); the time of IceT's ordered "over" (DVR) and of the exact MIP
//    composite (an MPI_Allreduce and two IceT z-buffer passes), the slowest rank's, median
//    over REPS. Megapixels per second are of the final image.
// 2. Memory: a u16 volume written by rank 0 plane by plane as an uncompressed TIFF stack
//    (FILE, default /tmp/fluoray_cluster_bench.tif), rendered across the ranks (DVR,
//    256x256); per rank the bytes of its brick with ghosts and its peak RSS
//    (getrusage) before reading and after the frame, against the whole volume's bytes.
// 3. March and combine: a 128x128x192 u8 volume of blobs over noise, held whole by every
//    rank, one channel marched across the ranks (RankMarcher::March) at IMAGE² (default
//    256) with THREADS threads per rank (default 1), translucent (alpha 0.1: no ray stops
//    early) and opaque (alpha 1, falloff 2: most rays stop early), by the relay (exact)
//    and by IceT's over of bricks marched at once (early termination off); the slowest
//    rank's time, median over REPS (default 3), and on rank 0 the same march in one
//    process (RenderChannel), with the largest difference per component from it.
// Not a Google Benchmark program: each rank is one MPI process and they time together.
#include <sys/resource.h>
#include <tiffio.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "api/default_scene.h"
#include "cluster/brick_provider.h"
#include "cluster/composite_channel.h"
#include "cluster/icet_compositor.h"
#include "cluster/mpi_job.h"
#include "cluster/rank_marcher.h"
#include "core/brick_layout.h"
#include "core/camera.h"
#include "core/parallel.h"
#include "core/phantom.h"
#include "raymarch/render.h"
#include "render/scene_renderer.h"

using namespace fluoray;
using namespace fluoray::cluster;

namespace {

double PeakRssMiB() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // KiB on Linux
}

ChannelImage RandomImage(int size, int rank, bool mip) {
    ChannelImage img(size, size, mip);
    std::mt19937 rng(7u + unsigned(rank));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (size_t p = 0; p < img.image.PixelCount(); ++p) {
        if (u(rng) < 0.33f) continue;
        const float a = u(rng);
        for (int c = 0; c < 3; ++c) img.image.rgba[p * 4 + size_t(c)] = a * u(rng);
        img.image.rgba[p * 4 + 3] = a;
        img.image.depth[p] = u(rng);
        if (mip) img.maxValue[p] = u(rng), img.attribute[p] = u(rng);
    }
    return img;
}

// The slowest rank's seconds for `f`, median over reps.
template <typename F>
double Time(const MpiJob &job, int reps, F f) {
    std::vector<double> runs;
    for (int r = 0; r < reps; ++r) {
        job.Barrier();
        const auto t0 = std::chrono::steady_clock::now();
        f();
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const std::vector<double> all = job.Gather(s);
        if (job.Rank() == 0) runs.push_back(*std::max_element(all.begin(), all.end()));
    }
    if (runs.empty()) return 0.0;
    std::sort(runs.begin(), runs.end());
    return runs[runs.size() / 2];
}

// Balls of signal over hashed noise, u16, written as an uncompressed TIFF stack plane by
// plane: the file of any size without the volume in memory.
void WritePlanes(const std::string &path, glm::ivec3 size) {
    TIFF *tif = TIFFOpen(path.c_str(), "w");
    if (!tif) {
        std::fprintf(stderr, "cluster_composite: cannot write %s\n", path.c_str());
        std::exit(1);
    }
    std::vector<uint16_t> plane(size_t(size.x) * size_t(size.y));
    const glm::vec3 c(size), centres[3] = {c * 0.3f, c * 0.5f, c * glm::vec3(0.7f, 0.4f, 0.6f)};
    const float r2 = 0.04f * glm::dot(c, c) / 3.0f;
    for (int z = 0; z < size.z; ++z) {
        for (int y = 0; y < size.y; ++y)
            for (int x = 0; x < size.x; ++x) {
                float v = 200.0f * HashUniform(3, uint64_t(x) + uint64_t(size.x) * y, uint64_t(z));
                for (const glm::vec3 &k : centres) {
                    const glm::vec3 d = glm::vec3(x, y, z) - k;
                    v += 3500.0f * std::exp(-glm::dot(d, d) / r2);
                }
                plane[size_t(x) + size_t(size.x) * size_t(y)] = uint16_t(std::min(v, 65535.0f));
            }
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(size.x));
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(size.y));
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, 16);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
        TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(size.y));
        TIFFWriteEncodedStrip(tif, 0, plane.data(), tmsize_t(plane.size() * 2));
        TIFFWriteDirectory(tif);
    }
    TIFFClose(tif);
}

}  // namespace

int main(int argc, char **argv) {
    MpiJob job;
    const std::string what = argc > 1 ? argv[1] : "composite";
    std::vector<int> sizes = {256, 512, 1024, 2048};
    glm::ivec3 vsize(256, 256, 256);
    int reps = 5;
    if (what == "composite" && argc > 2) {
        sizes.clear();
        std::stringstream ss(argv[2]);
        for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::atoi(s.c_str()));
    }
    if (what == "composite" && argc > 3) reps = std::max(1, std::atoi(argv[3]));
    if (what == "memory" && argc > 2)
        std::sscanf(argv[2], "%dx%dx%d", &vsize.x, &vsize.y, &vsize.z);
    const bool root = job.Rank() == 0;
    const double rssStart = PeakRssMiB();

    // 1. Compositing.
    if (what == "composite") {
        IceTCompositor icet(job);
        std::vector<int> order;
        for (int r = 0; r < job.Size(); ++r) order.push_back(r);
        if (root) std::printf("ranks %d: image, DVR over ms, MIP ms, DVR Mpixel/s\n", job.Size());
        for (int size : sizes) {
            const ChannelImage dvr = RandomImage(size, job.Rank(), false);
            const ChannelImage mip = RandomImage(size, job.Rank(), true);
            const double tOver =
                Time(job, reps, [&] { (void)CompositeChannel(job, icet, dvr, order, false); });
            const double tMip =
                Time(job, reps, [&] { (void)CompositeChannel(job, icet, mip, order, true); });
            if (root)
                std::printf("  %4dx%-4d %9.2f %9.2f %9.1f\n", size, size, tOver * 1e3, tMip * 1e3,
                            double(size) * size / tOver / 1e6);
        }
        return 0;
    }

    // 3. March and combine.
    if (what == "march") {
        const int image = argc > 2 ? std::max(16, std::atoi(argv[2])) : 256;
        reps = argc > 3 ? std::max(1, std::atoi(argv[3])) : 3;
        SetThreadCount(argc > 4 ? std::max(1, std::atoi(argv[4])) : 1);
        const glm::ivec3 size(128, 128, 192);
        Volume v(size, VoxelType::U8);
        for (int z = 0; z < size.z; ++z)
            for (int y = 0; y < size.y; ++y)
                for (int x = 0; x < size.x; ++x) {
                    const glm::vec3 q = (glm::vec3(x, y, z) + 0.5f) / glm::vec3(size) - 0.5f;
                    const float blob = std::exp(-10.0f * glm::dot(q, q)) +
                                       0.6f * std::exp(-40.0f * glm::dot(q - 0.25f, q - 0.25f));
                    const float n = HashUniform(7, v.Index(x, y, z));
                    v.SetValue(x, y, z,
                               std::floor(250.0f * std::min(1.0f, 0.8f * blob + 0.2f * n)));
                }
        v.ComputeRange();
        CameraSettings cs;
        cs.angles.azimuth = 30.0;
        cs.angles.elevation = -15.0;
        const Camera camera = OrbitCamera(v.WorldBounds(), cs, image, image);
        RankMarcher relay(job, {}, DvrComposite::Relay), over(job, {}, DvrComposite::IceT);
        if (root)
            std::printf(
                "ranks %d, %dx%d, volume 128x128x192 u8: ms (slowest rank, median of %d); "
                "max |difference| from one process\n",
                job.Size(), image, image, reps);
        for (int opaque = 0; opaque < 2; ++opaque) {
            TransferFunction tf;
            tf.alpha = opaque ? 1.0f : 0.1f;
            if (opaque) tf.gamma3d = 2.0f;
            const MarchSettings ms;
            ChannelImage one, a, b;
            double tOne = 0.0;
            if (root) {
                const auto t0 = std::chrono::steady_clock::now();
                for (int r = 0; r < reps; ++r) one = RenderChannel(v, tf, ms, camera);
                tOne =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                    reps;
            }
            const double tRelay = Time(job, reps, [&] { a = relay.March(v, tf, ms, camera, {}); });
            const double tOver = Time(job, reps, [&] { b = over.March(v, tf, ms, camera, {}); });
            if (!root) continue;
            auto worst = [&](const ChannelImage &m) {
                float w = 0.0f;
                for (size_t i = 0; i < one.image.rgba.size(); ++i)
                    w = std::max(w, std::fabs(one.image.rgba[i] - m.image.rgba[i]));
                return w;
            };
            std::printf("  %-11s one process %8.1f | relay %8.1f (%.1e) | IceT over %8.1f (%.1e)\n",
                        opaque ? "opaque" : "translucent", tOne * 1e3, tRelay * 1e3, worst(a),
                        tOver * 1e3, worst(b));
        }
        return 0;
    }

    // 2. Memory: a rank holds its brick, not the volume. Rank 0 writes the file a plane at
    // a time (no rank ever holds the volume), then every rank reads its brick of it.
    const std::string path = argc > 3 ? argv[3] : "/tmp/fluoray_cluster_bench.tif";
    if (root) WritePlanes(path, vsize);
    job.Barrier();
    const double rssBefore = PeakRssMiB();
    auto bricks = std::make_shared<RankBrickProvider>(job, ReadOptions{});
    Scene scene = DefaultScene({path}, {bricks->Info(path)});
    scene.width = scene.height = 256;
    RankMarcher marcher(job, bricks);
    RenderOptions options;
    options.marcher = &marcher;
    const auto t0 = std::chrono::steady_clock::now();
    (void)RenderScene(scene, *bricks, options);
    const double frame =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::vector<double> brick = job.Gather(double(bricks->BrickBytes()) / 1048576.0);
    const std::vector<double> before = job.Gather(rssBefore);
    const std::vector<double> after = job.Gather(PeakRssMiB());
    const std::vector<double> times = job.Gather(frame);
    if (root) {
        const double whole = double(vsize.x) * vsize.y * vsize.z * 2 / 1048576.0;
        std::printf("volume %dx%dx%d u16 = %.1f MiB; start RSS %.1f MiB\n", vsize.x, vsize.y,
                    vsize.z, whole, rssStart);
        std::printf(
            "  rank  brick+ghosts MiB  RSS before MiB  peak RSS MiB  growth MiB  frame s\n");
        for (int r = 0; r < job.Size(); ++r)
            std::printf("  %4d  %16.1f  %14.1f  %12.1f  %10.1f  %7.2f\n", r, brick[size_t(r)],
                        before[size_t(r)], after[size_t(r)], after[size_t(r)] - before[size_t(r)],
                        times[size_t(r)]);
    }
    return 0;
}
