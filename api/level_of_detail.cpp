#include "api/level_of_detail.h"

#include <algorithm>
#include <limits>

#include "api/volume_ref.h"

namespace fluoray {

double PixelFootprint(const Camera &camera, const Box &bounds) {
    const double perPixel = 2.0 * camera.halfHeight / double(std::max(camera.height, 1));
    if (camera.projection == Projection::Orthographic) return perPixel;
    double nearest = std::numeric_limits<double>::max();
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 corner((i & 1) ? bounds.hi.x : bounds.lo.x,
                                (i & 2) ? bounds.hi.y : bounds.lo.y,
                                (i & 4) ? bounds.hi.z : bounds.lo.z);
        nearest = std::min(nearest, glm::dot(corner - camera.position, camera.forward));
    }
    return std::max(nearest, 0.0) * perPixel;
}

int ChooseLevel(const std::vector<LevelInfo> &levels, const Camera &camera, const Box &bounds) {
    const double footprint = PixelFootprint(camera, bounds) * (1.0 + 1e-9);
    int chosen = 0;
    for (size_t l = 1; l < levels.size(); ++l) {
        // The voxel size that matters: the largest spacing among the axes this level
        // coarsens (an axis kept at level 0's resolution loses nothing).
        double size = 0.0;
        for (int k = 0; k < 3; ++k)
            if (levels[l].spacing[k] > levels[0].spacing[k] * (1.0 + 1e-9))
                size = std::max(size, levels[l].spacing[k]);
        if (size <= footprint) chosen = int(l);
    }
    return chosen;
}

glm::dvec3 LevelSpacing(const DatasetInfo &info, int level) {
    if (info.levels.empty() || level <= 0 || level >= int(info.levels.size())) return info.spacing;
    const glm::dvec3 extent = glm::dvec3(info.levels[0].size) * info.spacing;
    return extent / glm::dvec3(info.levels[size_t(level)].size);
}

std::map<std::string, int> FrameLevels(const Scene &scene, VolumeProvider &volumes, int forced) {
    std::map<std::string, int> levels;
    std::map<std::string, DatasetInfo> infos;
    Box bounds;
    bool any = false;
    for (const Group &g : scene.layers)
        for (const Channel &c : g.channels) {
            if (!g.visible || !c.visible) continue;
            const std::string address = DatasetAddress(c.source);
            auto it = infos.find(address);
            if (it == infos.end()) it = infos.emplace(address, volumes.Info(address)).first;
            const DatasetInfo &info = it->second;
            const glm::ivec3 size = info.levels.empty() ? info.size : info.levels[0].size;
            const glm::dvec3 spacing =
                c.source.spacing != glm::dvec3(0.0) ? c.source.spacing : info.spacing;
            const Box b{glm::vec3(0.0f), glm::vec3(glm::dvec3(size) * spacing)};
            bounds.lo = any ? glm::min(bounds.lo, b.lo) : b.lo;
            bounds.hi = any ? glm::max(bounds.hi, b.hi) : b.hi;
            any = true;
        }
    if (!any) return levels;
    const Camera camera = SceneCameraFor(scene, bounds);
    for (const auto &[address, info] : infos) {
        if (info.levels.empty()) continue;
        // The voxel sizes the levels are rendered at (level 0's spacing as the header
        // states it after the spacing defaults).
        std::vector<LevelInfo> rendered = info.levels;
        for (size_t l = 0; l < rendered.size(); ++l)
            rendered[l].spacing = LevelSpacing(info, int(l));
        levels[address] = forced >= 0 ? forced : ChooseLevel(rendered, camera, bounds);
    }
    return levels;
}

}  // namespace fluoray
