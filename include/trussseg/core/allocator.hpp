#pragma once
// Process-wide allocator policy for steady per-scan latency.
//
// Segmenting a scan allocates and frees buffers of several megabytes (neighbour lists, normals,
// hash grids). With glibc's default policy the freed memory is handed back to the kernel (munmap,
// heap trimming) and every later scan takes a page fault on each 4 KiB page it touches again; in a
// virtual machine that doubled the improved mode's latency (18 -> 36 ms per scan here). Keeping
// freed memory in the process avoids that without raising the peak. This is a process setting, so
// the library never changes it by itself: applications call this once at start-up (the trussseg
// CLI and benchmarks do).
namespace trussseg {

/// Keep freed memory in the process instead of returning it to the kernel after each scan.
/// Returns false where the C library offers no such control (then nothing changed).
bool retain_freed_memory();

}  // namespace trussseg
