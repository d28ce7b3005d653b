// The fluoray side of bench/compare_vtk.sh, as two modes of raymarch_bench:
//
//   raymarch_bench --race-write DIR [WxHxD]
//       generates the race volume once and writes DIR/volume.raw (u16, x fastest) and
//       DIR/scene.txt (sizes, transfer-function table and both cameras, for vtk_render.py)
//   raymarch_bench --race-render DIR dvr|mip ortho|persp [frames] [reference]
//       reads DIR/volume.raw (so the peak memory is the renderer's, not the generator's),
//       renders one warm-up and `frames` timed frames at 1024², writes
//       DIR/fluoray_<mode>_<proj>.png and prints one line of key=value results.
#pragma once

int RaceMain(int argc, char **argv);
