#pragma once
// The process's allocator policy (glibc's malloc; a no-op elsewhere).

namespace ets {

/// Keeps the memory the process frees for its own reuse: blocks of up to 1 GiB come from the
/// heap, not from mmap, and a freed heap top stays mapped (up to 1 GiB). With glibc's defaults
/// a kernel's large per-call arrays (a Hessian's triplets and sparse temporaries) are mapped
/// afresh and handed back at each call, which then takes a page fault per 4 kiB page it
/// touches, and on a virtual machine a fault is dear: a loose 4000-granule bed's Hessian spent
/// 40 % of its time in them (docs/numerics.md, *OpenMP*). The process keeps what it freed
/// instead of returning it (peak RSS 3–20 % higher on 4000-granule benches). Call once, first
/// thing in main.
void keep_freed_memory();

}  // namespace ets
