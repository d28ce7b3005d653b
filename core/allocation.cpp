#include "core/allocation.h"

#include <malloc.h>

namespace fluoray {

void KeepLargeAllocations() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 32 << 20);   // glibc's largest allowed threshold
    mallopt(M_TRIM_THRESHOLD, 512 << 20);  // do not hand the heap's top back each frame
#endif
}

}  // namespace fluoray
