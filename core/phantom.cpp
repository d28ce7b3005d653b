#include "core/phantom.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/math.h"
#include "core/parallel.h"

namespace fluoray {

namespace {

uint64_t Mix64(uint64_t x) {
    // splitmix64 finaliser: a good bijective mix of a counter.
    x += 0x9E3779B97F4A7C15ull;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
    return x ^ (x >> 31);
}

// Smooth value noise in [0, 1) on a lattice of the given cell size, for texture.
float ValueNoise(uint32_t seed, glm::vec3 p, float cell) {
    glm::vec3 q = p / cell;
    glm::ivec3 i = glm::ivec3(glm::floor(q));
    glm::vec3 f = q - glm::vec3(i);
    f = f * f * (3.0f - 2.0f * f);
    auto h = [&](int dx, int dy, int dz) {
        uint64_t k = (uint64_t(uint32_t(i.x + dx)) << 42) ^ (uint64_t(uint32_t(i.y + dy)) << 21) ^
                     uint64_t(uint32_t(i.z + dz));
        return HashUniform(seed, k, 7);
    };
    float c00 = Mix(h(0, 0, 0), h(1, 0, 0), f.x), c10 = Mix(h(0, 1, 0), h(1, 1, 0), f.x);
    float c01 = Mix(h(0, 0, 1), h(1, 0, 1), f.x), c11 = Mix(h(0, 1, 1), h(1, 1, 1), f.x);
    return Mix(Mix(c00, c10, f.y), Mix(c01, c11, f.y), f.z);
}

struct Grid {
    glm::ivec3 size;
    std::vector<float> v;
    float &At(int x, int y, int z) {
        return v[size_t(x) + size_t(size.x) * (y + size_t(size.y) * z)];
    }
};

// Writes max(existing, value·profile) over a box around centre, in voxel units.
template <typename F>
void Splat(Grid &g, glm::vec3 lo, glm::vec3 hi, F &&profile) {
    glm::ivec3 a = glm::max(glm::ivec3(glm::floor(lo)), glm::ivec3(0));
    glm::ivec3 b = glm::min(glm::ivec3(glm::ceil(hi)), g.size - 1);
    for (int z = a.z; z <= b.z; ++z)
        for (int y = a.y; y <= b.y; ++y)
            for (int x = a.x; x <= b.x; ++x) {
                float w = profile(glm::vec3(x, y, z));
                float &d = g.At(x, y, z);
                d = std::max(d, w);
            }
}

void AddNuclei(Grid &g, const PhantomSettings &s, uint32_t seed) {
    glm::vec3 n(g.size);
    // Anisotropy: keep nuclei round in physical space.
    glm::vec3 sp(s.spacing);
    for (int k = 0; k < s.nuclei; ++k) {
        glm::vec3 c(HashUniform(seed, k, 1) * n.x, HashUniform(seed, k, 2) * n.y,
                    (0.2f + 0.6f * HashUniform(seed, k, 3)) * n.z);
        float rPhys = (0.06f + 0.05f * HashUniform(seed, k, 4)) * std::min(n.x * sp.x, n.y * sp.y);
        glm::vec3 r =
            glm::vec3(rPhys) / sp * glm::vec3(1.0f, 0.8f + 0.3f * HashUniform(seed, k, 5), 0.8f);
        float bright = 0.5f + 0.5f * HashUniform(seed, k, 6);
        Splat(g, c - r * 1.2f, c + r * 1.2f, [&](glm::vec3 p) {
            glm::vec3 d = (p - c) / r;
            float q = glm::dot(d, d);
            if (q > 1.44f) return 0.0f;
            float edge = 1.0f - SmoothStep(0.8f, 1.2f, std::sqrt(q));
            float texture = 0.6f + 0.4f * ValueNoise(seed + 11u, p * sp, 1.2f);
            return bright * edge * texture;
        });
    }
}

void AddFilaments(Grid &g, const PhantomSettings &s, uint32_t seed) {
    glm::vec3 n(g.size);
    glm::vec3 sp(s.spacing);
    float minSp = float(std::min(s.spacing.x, std::min(s.spacing.y, s.spacing.z)));
    for (int k = 0; k < s.filaments; ++k) {
        // A smooth random walk in physical space, splatted as a tube.
        glm::vec3 p = glm::vec3(HashUniform(seed, k, 1), HashUniform(seed, k, 2),
                                0.1f + 0.8f * HashUniform(seed, k, 3)) *
                      n * sp;
        float th = 2.0f * kPi * HashUniform(seed, k, 4),
              ph = 0.3f * (HashUniform(seed, k, 5) - 0.5f);
        float radius = (0.9f + 0.8f * HashUniform(seed, k, 6)) * minSp;
        float bright = 0.4f + 0.6f * HashUniform(seed, k, 7);
        int steps = int(1.5f * std::max(n.x * sp.x, n.y * sp.y) / (0.5f * minSp));
        for (int i = 0; i < steps; ++i) {
            th += 0.08f * (HashUniform(seed, k * 100000 + i, 8) - 0.5f);
            ph = Clamp(ph + 0.05f * (HashUniform(seed, k * 100000 + i, 9) - 0.5f), -0.5f, 0.5f);
            glm::vec3 dir(std::cos(th) * std::cos(ph), std::sin(th) * std::cos(ph), std::sin(ph));
            p += dir * (0.5f * minSp);
            glm::vec3 c = p / sp;
            if (c.x < -4 || c.y < -4 || c.z < -4 || c.x > n.x + 4 || c.y > n.y + 4 || c.z > n.z + 4)
                break;
            glm::vec3 r = glm::vec3(2.0f * radius) / sp;
            Splat(g, c - r, c + r, [&](glm::vec3 q) {
                glm::vec3 d = (q - c) * sp;
                float dd = glm::dot(d, d) / (radius * radius);
                return bright * std::exp(-dd);
            });
        }
    }
}

void AddSpots(Grid &g, const PhantomSettings &s, uint32_t seed) {
    glm::vec3 n(g.size);
    glm::vec3 sp(s.spacing);
    float minSp = float(std::min(s.spacing.x, std::min(s.spacing.y, s.spacing.z)));
    for (int k = 0; k < s.spots; ++k) {
        glm::vec3 c(HashUniform(seed, k, 1) * n.x, HashUniform(seed, k, 2) * n.y,
                    HashUniform(seed, k, 3) * n.z);
        float radius = (1.0f + 1.5f * HashUniform(seed, k, 4)) * minSp;
        float bright = 0.3f + 0.7f * HashUniform(seed, k, 5);
        glm::vec3 r = glm::vec3(2.5f * radius) / sp;
        Splat(g, c - r, c + r, [&](glm::vec3 q) {
            glm::vec3 d = (q - c) * sp;
            return bright * std::exp(-glm::dot(d, d) / (radius * radius));
        });
    }
}

}  // namespace

float HashUniform(uint32_t seed, uint64_t a, uint64_t b) {
    uint64_t h =
        Mix64(Mix64(uint64_t(seed) * 0x632BE59BD9B4E019ull ^ a) ^ (b * 0x9E3779B97F4A7C15ull));
    return float(h >> 40) * (1.0f / 16777216.0f);
}

Dataset MakePhantom(const PhantomSettings &s) {
    if (s.channels < 1 || s.channels > 3) throw Error("phantom: channels must be 1 to 3");
    Dataset ds;
    ds.info.path = "(phantom)";
    ds.info.format = "phantom";
    ds.info.size = s.size;
    ds.info.channels = s.channels;
    ds.info.frames = 1;
    ds.info.type = s.type;
    ds.info.spacing = s.spacing;
    ds.info.unit = "um";
    ds.info.spacingFromFile = true;
    const char *names[] = {"nuclei", "filaments", "spots"};
    for (int c = 0; c < s.channels; ++c) ds.info.channelInfo.push_back({names[c]});

    for (int c = 0; c < s.channels; ++c) {
        Grid g{s.size, std::vector<float>(size_t(s.size.x) * s.size.y * s.size.z, 0.0f)};
        uint32_t seed = s.seed * 7919u + uint32_t(c) * 104729u;
        if (c == 0) AddNuclei(g, s, seed);
        if (c == 1) AddFilaments(g, s, seed);
        if (c == 2) AddSpots(g, s, seed);

        Volume vol(s.size, s.type, s.spacing, "um");
        float full =
            s.type == VoxelType::U8 ? 255.0f : (s.type == VoxelType::U16 ? s.fullScale : 1.0f);
        // Depth fading (absorption and defocus deeper in the sample), background, noise.
        ParallelFor(s.size.z, [&](int64_t z) {
            float fade =
                s.size.z > 1 ? Mix(1.0f, s.depthFalloff, float(z) / float(s.size.z - 1)) : 1.0f;
            for (int y = 0; y < s.size.y; ++y)
                for (int x = 0; x < s.size.x; ++x) {
                    size_t i = vol.Index(x, y, int(z));
                    float noise = HashUniform(seed + 3u, i) + HashUniform(seed + 5u, i) - 1.0f;
                    float v =
                        s.background + g.v[i] * fade + s.noise * noise * (1.0f + 2.0f * g.v[i]);
                    vol.SetValue(x, y, int(z), Clamp(v, 0.0f, 1.0f) * full);
                }
        });
        vol.ComputeRange();
        if (s.type == VoxelType::U16) vol.headerMax = s.fullScale;
        ds.volumes.push_back(std::move(vol));
    }
    return ds;
}

}  // namespace fluoray
