// How to render a scene, as opposed to what it shows (core/scene.h): the choices that
// change the schedule but never the picture's meaning. Threads are process-wide
// (core/parallel.h, SetThreadCount).
#pragma once

#include <cstdint>
#include <string>

namespace fluoray {

enum class Engine {
    Fast,       // the packet and per-ray marchers with empty-space skipping
    Reference,  // the plain reference integrator: the same image bit for bit, only slower
};
const char *EngineName(Engine engine);  // "fast", "reference"
bool ParseEngine(const std::string &name, Engine *engine);

class ChannelMarcher;  // render/channel_marcher.h
class StageSink;       // render/stage_sink.h

struct RenderOptions {
    Engine engine = Engine::Fast;
    // Where the marches run (render/channel_marcher.h); null: in this process. Not owned.
    ChannelMarcher *marcher = nullptr;
    // When set, receives the frame's intermediate images (AOVs) as they are computed; the
    // frame is the same bit for bit. Null: nothing is computed or copied for them.
    StageSink *stages = nullptr;
    // Out-of-core rendering (docs/out_of_core.md): a channel whose volume (from its
    // header) holds more voxel bytes than this is rendered brick by brick from its file,
    // with at most this many bytes of bricks in memory; 0 = no budget, every volume is
    // loaded whole. Not applied under a marcher of its own (it reads its own bricks).
    uint64_t memoryBudgetBytes = 0;
};

// The default budget of the front doors (--memory-mb): half of MemAvailable
// (/proc/meminfo) when the command starts, 2 GiB when it is unknown.
uint64_t DefaultMemoryBudgetBytes();

}  // namespace fluoray
