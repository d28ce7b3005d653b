// FluoRender project files (.vrp, as FluoRender 2.26 writes them with wxFileConfig): INI
// text, "[section/path]" headers with spaces escaped as "\ ", "key=value" lines, values
// escaped (\\, \t, \n, \", optionally quoted).
//
// What is read into the Scene (everything else that affects the picture is reported):
// - [data/volume/N]: path (resolved against the project's folder), name, cur_chan,
//   cur_time; [data/volume/N/properties]: display, 3dgamma, boundary, contrast (the
//   offset), left_thresh, right_thresh, color, hsv (the luminance is its V), enable_alpha,
//   alpha, ambient (low shading), shininess (high shading), shading, samplerate, res
//   (spacing, times scl), x1_val…z2_val (clip fractions; FluoRender stores the lower
//   bounds negated and reads absolute values), gamma, brightness, hdr (the tone map:
//   FluoRender 2.26 applies the volume's, not the group's), colormap_mode, colormap_inv,
//   colormap, colormap_proj, colormap_lo_value, colormap_hi_value, alpha_power, inv, mode
//   (0 DVR, 1 MIP; with colormap_mode = 1, MIP becomes colour-mapped MIP), shadow,
//   shadow_darkness.
// - [views/0/layers/N]: groups (type 5: name, display, gamma/brightness/hdr, syncs, the
//   member volumes) and bare volumes (type 2).
// - [views/0/properties]: persp, aov, free, center, rotation, zero_quat, radius, scale,
//   obj_center, obj_trans, obj_rot, pin_rot_center, scale_mode (→ core/fluorender_camera.h),
//   backgroundcolor,
//   volmethod (1 layered, 2 depth, 3 composite), fog and fogintensity, gamma, brightness,
//   hdr (the view-level pass).
// FluoRender compatibility (Scene::fluorender, core/scene.h): a project's scene follows
// FluoRender where it departs from the spec: the gradient's z step, the fog's range from
// FluoRender's eye, and the pinned rotation centre (pin_rot_center = 1, or FluoRender's
// automatic pin when the displayed zoom exceeds 10), resolved at render time from the
// data (render/scene_renderer.h), the blend buffer, the shadow's depth range (nearclip,
// farclip), and for a view with a shadowed visible volume and [memory settings]
// mem swap = 0, FluoRender's interactive draw, as its movie export captured such views
// (FluoRenderCompat::interactive). docs/fluorender-fidelity.md gives the evidence.
// Keys that only FluoRender's user interface uses (scale bar, brushes, panels, memory
// settings, ...) are known and skipped silently. Unknown keys, and known features fluoray
// does not render (meshes, masks, white-shading modes), are collected into one warning.
// Values FluoRender derives on load (translation, centereyedist) are not used.
//
// Errors (fluoray::Error) name the project file, the line or the section and key: a line
// that is neither a section nor key=value, a value that does not parse or is out of range,
// a missing data file, a layer naming a volume the project does not hold.
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"

namespace fluoray {

// True for a .vrp file name (by extension, any case).
bool IsProjectFile(const std::string &path);

// Reads a project. Warnings (at most one, listing every ignored key) go to *warnings, or
// to stderr as "fluoray: warning: ..." when warnings is null. The scene's size is
// FluoRender's default canvas-less 512 × 512; callers set the canvas size.
Scene ReadProject(const std::string &path, std::vector<std::string> *warnings = nullptr);

// Parses project text. `name` is used in messages; `baseDir` resolves relative data paths
// ("" leaves them as written). `checkFiles`: fail when a data file does not exist.
Scene ParseProject(const std::string &text, const std::string &name, const std::string &baseDir,
                   std::vector<std::string> *warnings, bool checkFiles = true);

}  // namespace fluoray
