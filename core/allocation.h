// Process-wide allocation policy for programs that render frame after frame (the fluoray
// executable, the benchmarks).
#pragma once

namespace fluoray {

// Keeps freed frame-sized blocks (up to glibc's 32 MiB mmap limit) in the heap for the
// next frame instead of returning them to the kernel: a frame's buffers (a 1024² RGBA
// float image is 16 MiB) are then not faulted in anew every frame (page-fault handling
// was 4–8% of a fast frame's profile on this VM; the gain was not measured on its own).
// Peak memory is unchanged. Call once, early.
void KeepLargeAllocations();

}  // namespace fluoray
