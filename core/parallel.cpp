#include "core/parallel.h"

#include <memory>
#include <mutex>
#include <thread>

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

namespace fluoray {

namespace {
std::mutex gMutex;
std::unique_ptr<tbb::global_control> gControl;
int gThreads = 0;
}  // namespace

void SetThreadCount(int threads) {
    std::lock_guard<std::mutex> lock(gMutex);
    gControl.reset();
    gThreads = threads;
    if (threads > 0)
        gControl = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(threads));
}

int ThreadCount() {
    std::lock_guard<std::mutex> lock(gMutex);
    if (gThreads > 0) return gThreads;
    return tbb::info::default_concurrency();
}

void ParallelFor(int64_t n, const std::function<void(int64_t)> &body) {
    if (n <= 0) return;
    tbb::parallel_for(tbb::blocked_range<int64_t>(0, n, 1),
                      [&](const tbb::blocked_range<int64_t> &r) {
                          for (int64_t i = r.begin(); i < r.end(); ++i) body(i);
                      });
}

void ParallelForTiles(int width, int height, int tileSize, const std::function<void(ROI)> &body) {
    if (width <= 0 || height <= 0) return;
    int tx = (width + tileSize - 1) / tileSize, ty = (height + tileSize - 1) / tileSize;
    ParallelFor(int64_t(tx) * ty, [&](int64_t i) {
        int x0 = int(i % tx) * tileSize, y0 = int(i / tx) * tileSize;
        body(ROI{x0, std::min(x0 + tileSize, width), y0, std::min(y0 + tileSize, height)});
    });
}

}  // namespace fluoray
