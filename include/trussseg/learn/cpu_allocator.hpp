#pragma once
// A caching allocator for libtorch's CPU tensors.
//
// A training step or a scan's inference allocates and frees the same large activations over and
// over. glibc maps every block above its mmap threshold afresh and unmaps it on free, so each step
// faults every page of every activation in again; in the virtual machines this project runs on a
// first touch of a 4 KiB page costs about 9 us, more than the arithmetic of many layers. This
// allocator keeps freed blocks in size-class free lists for the rest of the run, and maps blocks of
// at least 1 MiB with MADV_HUGEPAGE (one fault per 2 MiB where the kernel has huge pages).
//
// It changes where tensors live, never what they hold: outputs are bit-identical with and without
// it (tests/learn/test_cpu_allocator.cpp).
#include <cstddef>
#include <cstdint>

namespace trussseg::learn {

struct CpuCacheConfig {
  /// Requests below this size go straight to aligned malloc/free (glibc's bins already serve them
  /// from the heap without faults).
  std::size_t min_cached = 16 << 10;
  /// From this size on, blocks are their own MADV_HUGEPAGE mappings instead of heap blocks.
  std::size_t huge_from = 1 << 20;
  /// Free cached bytes kept at most; past it a miss first returns every cached block to the system
  /// (a run whose shapes keep changing must not hold the union of all of them).
  std::size_t max_cached_free = std::size_t(6) << 30;
};

struct CpuCacheStats {
  std::uint64_t hits = 0, misses = 0;  ///< cached requests served from a free list / by the system
  std::size_t cached_free = 0;         ///< bytes in the free lists now
  std::size_t in_use = 0;              ///< bytes of cached-size blocks handed out and not yet freed
};

/// The size a cached request is rounded up to: four classes per power of two (at most 25 % more
/// than asked), multiples of 64 bytes.
std::size_t cpu_cache_class(std::size_t bytes);

/// Installs the caching allocator as libtorch's CPU allocator (c10::SetCPUAllocator) once per
/// process, unless the environment sets TRUSSSEG_CPU_CACHE=0; later calls do nothing. Returns
/// whether it is installed. Tensors allocated before the call are freed by the allocator that made
/// them (libtorch keeps each one's deleter).
bool install_cpu_cache(const CpuCacheConfig& config = {});

/// Counters of the installed allocator (all zero when it is not installed).
CpuCacheStats cpu_cache_stats();

/// Returns the free blocks the installed allocator holds to the system (nothing when it is not
/// installed): after loading a model, whose file's blocks are no size a scan asks for again.
void release_cpu_cache();

}  // namespace trussseg::learn
