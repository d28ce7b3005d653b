// FLUORAY_TARGET_CLONES: a hot scalar function compiled twice, for the baseline x86-64 and
// for AVX-512, the one the processor can run picked when the program starts (GCC's
// function multiversioning, an ifunc). Highway dispatches the SIMD kernels; this is for
// plain C++ loops that are not written as SIMD but still gain from AVX-512's 32 vector
// registers and encodings: the mesh raster's build, edge functions and depths and the
// hits' shading (bench/README.md, "Design choices"). AVX2 alone gained nothing there.
//
// The same image on every machine: the build turns off FMA contraction (CMakeLists.txt),
// so both clones do the same IEEE operations, and integer arithmetic is exact.
// GCC inlines a large callee into a clone only when it is always_inline
// (FLUORAY_ALWAYS_INLINE): called from two clones it no longer counts as called once, and
// the clones would call its baseline copy.
// Elsewhere (clang, other processors) the macro is empty: the baseline code only.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define FLUORAY_TARGET_CLONES __attribute__((target_clones("default", "avx512f")))
#else
#define FLUORAY_TARGET_CLONES
#endif
#define FLUORAY_ALWAYS_INLINE __attribute__((always_inline))
