#include "model/heap.h"

#include <cstdlib>  // defines __GLIBC__ on glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace stowsim::model {

void KeepTensorMemoryInHeap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_MAX, 0);              // never mmap: large blocks come from the heap
  mallopt(M_TRIM_THRESHOLD, 1 << 30);  // give back only a free heap top above 1 GiB
#endif
}

}  // namespace stowsim::model
