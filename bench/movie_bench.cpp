// Movie export of a 4D series: a generated 2-channel 256x256x64 u16 series of
// 210 time points (one uncompressed ImageJ TIFF each, 16 MiB, 3.4 GB in all: the paper's
// second case study) exported at 512x512 as PNG frames through the lazy dataset, the
// frame cache with read-ahead, RenderScene and WriteImage: the loop `fluoray movie`
// runs. Two passes share one cache: cold (page cache dropped first when run as root,
// so reads come from the disk) and cached (the cache holds every time point).
// Counters: frames/s and the share of wall time spent waiting for data, rendering and
// writing; read-ahead frames used; cache misses; peak cache bytes.
//
//   build-movie/movie_bench                       (series in $TMPDIR/fluoray-movie-bench)
//   FLUORAY_MOVIE_FRAMES=30 build-movie/movie_bench     (render only the first 30)
//   FLUORAY_MOVIE_IMAGE=256 ... (image side), FLUORAY_MOVIE_DIR=/big/disk/dir
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include <benchmark/benchmark.h>

#include "core/parallel.h"
#include "io/frame_cache.h"
#include "io/image_io.h"
#include "io/lazy_dataset.h"
#include "render/scene_renderer.h"
#include "tests/io/movie_test_util.h"

using namespace fluoray;

namespace {

constexpr int kTimePoints = 210;
const glm::ivec3 kSize{256, 256, 64};

int EnvInt(const char *name, int fallback) {
    const char *v = std::getenv(name);
    return v && std::atoi(v) > 0 ? std::atoi(v) : fallback;
}

std::string SeriesDir() {
    const char *d = std::getenv("FLUORAY_MOVIE_DIR");
    return d ? d : (std::filesystem::temp_directory_path() / "fluoray-movie-bench").string();
}

// Writes the series once (kept for later runs): 8 phantoms (new seeds), cycled, each
// time point scaled by 1 − 0.003·t to mimic bleaching.
std::string EnsureSeries() {
    const std::string dir = SeriesDir();
    char last[64];
    std::snprintf(last, sizeof last, "/bench_T%03d.tif", kTimePoints - 1);
    if (std::filesystem::exists(dir + last)) return dir + "/bench_T000.tif";
    std::filesystem::create_directories(dir);
    std::vector<Dataset> base;
    for (int k = 0; k < 8; ++k) {
        PhantomSettings ps;
        ps.size = kSize, ps.channels = 2, ps.seed = uint32_t(1000 + k);
        base.push_back(MakePhantom(ps));
    }
    for (int t = 0; t < kTimePoints; ++t) {
        Dataset d = base[size_t(t % 8)];
        const float bleach = 1.0f - 0.003f * float(t);
        for (Volume &v : d.volumes) {
            uint16_t *p = v.Data<uint16_t>();
            for (size_t i = 0; i < v.VoxelCount(); ++i)
                p[i] = uint16_t(float(p[i]) * bleach + 0.5f);
        }
        char name[64];
        std::snprintf(name, sizeof name, "/bench_T%03d.tif", t);
        movietest::WriteHyperstack(dir + name, {&d.volumes[0], &d.volumes[1]}, 2, 1, 4095.0);
    }
    return dir + "/bench_T000.tif";
}

// The cache-backed provider `fluoray movie` uses (api/lazy_provider.h), cut down.
class CacheProvider : public VolumeProvider {
  public:
    explicit CacheProvider(FrameCache &cache) : cache_(cache) {}
    const Volume &Get(const VolumeRef &ref, int frame) override {
        const int t = ref.frame >= 0 ? ref.frame : frame;
        if (!pin_ || pin_->t != t) {
            auto start = std::chrono::steady_clock::now();
            pin_ = cache_.Get(t);
            waitSeconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        }
        return pin_->volumes[size_t(ref.channel)];
    }
    void Release() { pin_.reset(); }
    double waitSeconds = 0.0;

  private:
    FrameCache &cache_;
    FramePtr pin_;
};

// What both passes share: the series, its frame cache, the scene and the output folder.
struct MovieExport {
    std::unique_ptr<LazyDataset> dataset;
    std::unique_ptr<FrameCache> cache;
    Scene scene;
    std::string outDir;
};

MovieExport &SharedExport() {
    static MovieExport s = [] {
        MovieExport s;
        const std::string first = EnsureSeries();
        s.dataset = LazyDataset::Open(first);
        LazyDataset *ds = s.dataset.get();
        const uint64_t fb = ds->FrameBytes();
        // Room for every time point: the second pass is served from memory.
        s.cache = std::make_unique<FrameCache>(
            ds->Frames(), [ds](int t) { return ds->ReadFrame(t); }, fb * (kTimePoints + 1), fb);
        const int side = EnvInt("FLUORAY_MOVIE_IMAGE", 512);
        s.scene.width = s.scene.height = side;
        Group g;
        for (int c = 0; c < 2; ++c) {
            Channel ch;
            ch.source = VolumeRef{first, c, -1};
            ch.tf.color = DefaultChannelColor(c, 2);
            g.channels.push_back(ch);
        }
        s.scene.layers.push_back(g);
        s.outDir = SeriesDir() + "/frames";
        std::filesystem::create_directories(s.outDir);
        return s;
    }();
    return s;
}

void ExportPass(benchmark::State &state, bool cold) {
    MovieExport &s = SharedExport();
    const int frames = std::min(EnvInt("FLUORAY_MOVIE_FRAMES", kTimePoints), kTimePoints);
    bool dropped = false;
    if (cold) {
        std::ofstream drop("/proc/sys/vm/drop_caches");
        if (drop << "3" << std::flush) dropped = true;
    }
    for (auto _ : state) {
        CacheProvider provider(*s.cache);
        const FrameCacheStats before = s.cache->Stats();
        double renderSeconds = 0.0, writeSeconds = 0.0;
        const auto start = std::chrono::steady_clock::now();
        for (int t = 0; t < frames; ++t) {
            std::vector<int> next;
            for (int k = t + 1; k < frames && k <= t + 16; ++k) next.push_back(k);
            s.cache->SetSchedule(next);
            Scene scene = s.scene;
            scene.frame = t;
            auto r0 = std::chrono::steady_clock::now();
            Image img = RenderScene(scene, provider);
            renderSeconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
            auto w0 = std::chrono::steady_clock::now();
            char name[64];
            std::snprintf(name, sizeof name, "/f_%03d.png", t);
            WriteImage(s.outDir + name, img);
            writeSeconds +=
                std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
            provider.Release();
        }
        const double total =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        const FrameCacheStats st = s.cache->Stats();
        state.counters["frames_per_s"] = frames / total;
        state.counters["read_wait_share"] = provider.waitSeconds / total;
        state.counters["render_share"] = (renderSeconds - provider.waitSeconds) / total;
        state.counters["write_share"] = writeSeconds / total;
        state.counters["frames"] = frames;
        state.counters["read_ahead_used"] = double(st.readAheadUsed - before.readAheadUsed);
        state.counters["misses"] = double(st.misses - before.misses);
        state.counters["hits"] = double(st.hits - before.hits);
        state.counters["reader_seconds"] = st.readSeconds - before.readSeconds;
        state.counters["peak_cache_MiB"] = double(st.peakBytes) / 1048576.0;
        state.counters["page_cache_dropped"] = cold ? double(dropped) : 0.0;
    }
}

void BM_MovieExportCold(benchmark::State &state) {
    ExportPass(state, true);
}
void BM_MovieExportCached(benchmark::State &state) {
    ExportPass(state, false);
}

BENCHMARK(BM_MovieExportCold)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_MovieExportCached)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
