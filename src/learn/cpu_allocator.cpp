#include "trussseg/learn/cpu_allocator.hpp"

#include <c10/core/CPUAllocator.h>
#include <sys/mman.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <unordered_map>
#include <vector>

namespace trussseg::learn {

std::size_t cpu_cache_class(std::size_t bytes) {
  if (bytes <= 64) return 64;
  const int top = std::bit_width(bytes) - 1;  // 2^top <= bytes < 2^(top+1)
  const std::size_t step = std::max<std::size_t>(64, std::size_t(1) << std::max(top - 2, 0));
  return (bytes + step - 1) / step * step;
}

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;
constexpr std::size_t kAlignment = 64;  // what c10's own allocator guarantees (AVX-512 lines)

/// A mapping of `bytes` (a multiple of 4 KiB) starting on a 2 MiB boundary, so that the kernel can
/// back all of it with huge pages; nullptr if the system has no memory for it.
void* map_huge(std::size_t bytes) {
  const std::size_t span = bytes + kHugePage;
  void* raw = ::mmap(nullptr, span, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto start = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (start + kHugePage - 1) & ~(kHugePage - 1);
  if (aligned > start) ::munmap(raw, aligned - start);
  const std::uintptr_t end = start + span, used_end = aligned + bytes;
  if (end > used_end) ::munmap(reinterpret_cast<void*>(used_end), end - used_end);
  void* p = reinterpret_cast<void*>(aligned);
  ::madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without THP the pages are ordinary ones
  return p;
}

void* aligned_malloc(std::size_t bytes) {
  void* p = nullptr;
  return ::posix_memalign(&p, kAlignment, bytes) == 0 ? p : nullptr;
}

class CachingCpuAllocator final : public c10::Allocator {
 public:
  explicit CachingCpuAllocator(const CpuCacheConfig& config) : config_(config) {}

  c10::DataPtr allocate(std::size_t bytes) const override {
    void* p = bytes == 0 ? nullptr : obtain(bytes);
    if (bytes != 0 && !p) throw std::bad_alloc();
    return {p, p, &release, c10::Device(c10::DeviceType::CPU)};
  }
  c10::DeleterFnPtr raw_deleter() const override { return &release; }

  CpuCacheStats stats() const {
    std::lock_guard lock(mutex_);
    return stats_;
  }

  void release() const {
    std::lock_guard lock(mutex_);
    flush();
  }

  static CachingCpuAllocator* instance;

 private:
  static void release(void* p) {
    if (p) instance->give_back(p);
  }

  void* obtain(std::size_t bytes) const {
    if (bytes < config_.min_cached) return aligned_malloc(bytes);
    const std::size_t size = cpu_cache_class(bytes);
    std::lock_guard lock(mutex_);
    // The request's own class, else the next ones up to twice its size: a run whose sizes vary a
    // little from step to step then reuses what it freed instead of holding a block of each size.
    for (std::size_t c = size; c <= 2 * size; c = cpu_cache_class(c + 1)) {
      const auto it = free_.find(c);
      if (it == free_.end() || it->second.empty()) continue;
      void* p = it->second.back();
      it->second.pop_back();
      stats_.cached_free -= c;
      return hand_out(p, c, true);
    }
    if (stats_.cached_free > config_.max_cached_free) flush();
    void* p = size >= config_.huge_from ? map_huge(size) : aligned_malloc(size);
    if (!p && stats_.cached_free > 0) {  // out of memory: what the cache holds may make room
      flush();
      p = size >= config_.huge_from ? map_huge(size) : aligned_malloc(size);
    }
    return p ? hand_out(p, size, false) : nullptr;
  }

  void* hand_out(void* p, std::size_t size, bool hit) const {
    live_.emplace(p, size);
    stats_.in_use += size;
    ++(hit ? stats_.hits : stats_.misses);
    return p;
  }

  void give_back(void* p) const {
    std::lock_guard lock(mutex_);
    const auto it = live_.find(p);
    if (it == live_.end()) {  // below min_cached: never cached
      std::free(p);
      return;
    }
    const std::size_t size = it->second;
    live_.erase(it);
    stats_.in_use -= size;
    free_[size].push_back(p);
    stats_.cached_free += size;
  }

  /// Returns every cached free block to the system (the mutex is held).
  void flush() const {
    for (auto& [size, blocks] : free_) {
      for (void* p : blocks) size >= config_.huge_from ? void(::munmap(p, size)) : std::free(p);
      blocks.clear();
    }
    stats_.cached_free = 0;
  }

  CpuCacheConfig config_;
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::size_t, std::vector<void*>> free_;  ///< class size -> free blocks
  mutable std::unordered_map<void*, std::size_t> live_;               ///< cached blocks handed out
  mutable CpuCacheStats stats_;
};

CachingCpuAllocator* CachingCpuAllocator::instance = nullptr;

bool disabled_by_environment() {
  const char* v = std::getenv("TRUSSSEG_CPU_CACHE");
  return v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "off") == 0);
}

}  // namespace

bool install_cpu_cache(const CpuCacheConfig& config) {
  static const bool installed = [&] {
    if (disabled_by_environment()) return false;
    // Never deleted: tensors it made may be freed until the process ends.
    CachingCpuAllocator::instance = new CachingCpuAllocator(config);
    c10::SetCPUAllocator(CachingCpuAllocator::instance, /*priority=*/10);
    return true;
  }();
  return installed;
}

CpuCacheStats cpu_cache_stats() {
  return CachingCpuAllocator::instance ? CachingCpuAllocator::instance->stats() : CpuCacheStats{};
}

void release_cpu_cache() {
  if (CachingCpuAllocator::instance) CachingCpuAllocator::instance->release();
}

}  // namespace trussseg::learn
