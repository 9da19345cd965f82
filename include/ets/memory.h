#pragma once
// The process's allocator policy (glibc's malloc; a no-op elsewhere).

namespace ets {

/// Keeps the memory the process frees for its own reuse: blocks of up to 1 GiB come from the
/// heap, not from mmap, and a freed heap top stays mapped (up to 1 GiB). glibc's defaults map
/// and unmap every large per-evaluation array (a Hessian's triplets, an evaluation's face
/// terms), so each call takes a page fault per 4 kiB page it touches, and on a virtual
/// machine a fault is dear: a 4000-granule Hessian spent 40 % of its time in them
/// (docs/numerics.md). Call once, first thing in main.
void keep_freed_memory();

}  // namespace ets
