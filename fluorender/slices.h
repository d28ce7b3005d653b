// FluoRender's view-aligned slices (VolumeRenderer::draw_volume): how densely they sample
// a ray and where they lie, which FluoRender compatibility follows (FrameSetup::slices).
#pragma once

#include <glm/glm.hpp>

namespace fluoray {

// How densely FluoRender's slices sample a ray, relative to fluoray's r samples per voxel
// (MarchSettings::stepScale): FluoRender draws a volume as view-aligned slices
// (VolumeRenderer::draw_volume) whose normal is the view direction snapped toward the
// axes (compute_snapview, snap 0.4: a component below 0.3 in magnitude is dropped, one
// from 0.3 to 0.4 is scaled by 4·(|c| − 0.3)/|c|), taken into the texture's unit cube
// (scaled by the world extent n·spacing, then normalised: v). The slices lie
// dt = |(1/nx, 1/ny, 1/nz)| / R(v) / r apart in texture units along v, with R the rate
// scale of compute_rate_scale: for n = (nx/nz, ny/nz, √(sz/max(sx, sy)) when that ratio
// is in (1, 100), else 1) and a_i = 1/v_i over the components |v_i| ≥ 1e-4, R = n_i for
// one component, n_i·n_j·√(a_i² + a_j²)/√(n_i²a_i² + n_j²a_j²) for two, and
// n_x·n_y·n_z·√(a_x²a_y² + a_y²a_z² + a_z²a_x²)/√(n_x²a_x²n_y²a_y² + n_x²a_x²n_z²a_z² +
// n_y²a_y²n_z²a_z²) for three. Along a world ray d (unit) consecutive slices are
// dt/|v·(d/(n·spacing))| apart; fluoray steps 1/r voxels of index space, |d/spacing|
// per world unit. The ratio is independent of r: 1.019 for golgi (147 × 137 × 25 voxels
// of 0.351 × 0.351 × 0.388 µm) seen along z, 0.970 along x. 1 for degenerate input.
double FluoRenderSliceDensity(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir);

// Where those slices lie, in world units, for a volume of one brick (every volume under
// FluoRender's brick size of 256 voxels per side): the planes dot(x, normal) = far − k·
// spacing/r for k = 0, 1, ... and r the sample rate. TextureBrick::compute_polygons starts
// them at the brick's far corner along the slice normal and steps toward the eye by
// dt = |(1/nx, 1/ny, 1/nz)|/R/r in texture units; in the world the planes are
// perpendicular to the snapped view direction (normal, unit) and |normal·extent|·dt apart.
// The volume's box is [0, n·spacing]. spacing is 0 for degenerate input.
struct FluoRenderSlicePlanes {
    glm::dvec3 normal{0.0, 0.0, 1.0};
    double far = 0.0;      // dot(x, normal) of the far corner
    double spacing = 0.0;  // between planes at r = 1
};
FluoRenderSlicePlanes FluoRenderSlices(glm::ivec3 size, glm::dvec3 spacing, glm::dvec3 viewDir);

}  // namespace fluoray
