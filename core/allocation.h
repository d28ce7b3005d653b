// Process-wide allocation policy for programs that render frame after frame (the fluoray
// executable, the benchmarks).
#pragma once

namespace fluoray {

// Keeps freed frame-sized blocks (up to glibc's 32 MiB mmap limit) in the heap for the
// next frame instead of returning them to the kernel: a frame's buffers (a 1024² RGBA
// float image is 16 MiB) are then not faulted in anew every frame, which costs about
// 5% of a fast frame on a virtual machine. Peak memory is unchanged. Call once, early.
void KeepLargeAllocations();

}  // namespace fluoray
