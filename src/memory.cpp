// The glibc adapter: the allocator policy (<malloc.h> is included nowhere else).
#include "ets/memory.h"

#include <cstdlib>  // defines __GLIBC__ under glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace ets {

void keep_freed_memory() {
#if defined(__GLIBC__)
  constexpr int kKeep = 1 << 30;  // bytes
  // A policy, not a requirement: where glibc refuses a value, its default stays.
  mallopt(M_MMAP_THRESHOLD, kKeep);
  mallopt(M_TRIM_THRESHOLD, kKeep);
#endif
}

}  // namespace ets
