#include "cli/huge_heap.hpp"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <string>

namespace labseq::cli {

namespace {

std::uintptr_t hugePageSize() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/hpage_pmd_size");
  std::uintptr_t size = 0;
  in >> size;
  return size >= 4096 && (size & (size - 1)) == 0 ? size : std::uintptr_t{2} << 20;
}

}  // namespace

bool transparentHugePagesOn() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string modes;
  std::getline(in, modes);
  return in && modes.find("[never]") == std::string::npos;
}

bool useHugePageHeap(std::size_t bytes) {
  if (!kGlibcHeap || !transparentHugePagesOn()) return false;
  // Allocations up to glibc's largest mmap threshold come from the heap, and the heap is never
  // given back, so the advised range stays the one in use.
  if (!mallopt(M_MMAP_THRESHOLD, 32 << 20) || !mallopt(M_TRIM_THRESHOLD, INT_MAX)) return false;
  // One allocation larger than the free top of the heap makes glibc grow it by the allocation plus
  // the top pad; freeing it leaves all of that as the heap's free top.
  mallopt(M_TOP_PAD, static_cast<int>(std::min<std::size_t>(bytes, INT_MAX / 2)));
  void* probe = std::malloc(1 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
  if (!probe) return false;
  const auto start = reinterpret_cast<std::uintptr_t>(probe);
  std::free(probe);
  const auto end = reinterpret_cast<std::uintptr_t>(::sbrk(0));
  const std::uintptr_t huge = hugePageSize();
  const std::uintptr_t from = (start + huge - 1) & ~(huge - 1), to = end & ~(huge - 1);
  // glibc falls back to mmap when the heap cannot grow in place: then the probe is not below the break.
  if (end <= start || to <= from || to - from < huge) return false;
  return ::madvise(reinterpret_cast<void*>(from), to - from, MADV_HUGEPAGE) == 0;
}

}  // namespace labseq::cli
