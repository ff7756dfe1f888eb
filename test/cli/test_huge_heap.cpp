// The labseq program's heap (cli/huge_heap.hpp): its own executable, as it changes glibc's settings
// for the whole process.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "cli/huge_heap.hpp"

namespace {

// The VmFlags line of the mapping that holds `p`, from /proc/self/smaps.
std::string flagsOfMapping(const void* p) {
  const auto at = reinterpret_cast<std::uintptr_t>(p);
  std::ifstream in("/proc/self/smaps");
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    std::uintptr_t from = 0, to = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> from >> dash >> to && dash == '-' && line.find(' ') != std::string::npos && line.find(':') > line.find(' ')) {
      inside = from <= at && at < to;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

}  // namespace

TEST_CASE("the program's heap is advised for huge pages and holds large allocations") {
  const bool advised = labseq::cli::useHugePageHeap();
  if (!labseq::cli::kGlibcHeap || !labseq::cli::transparentHugePagesOn()) {
    CHECK_FALSE(advised);  // AddressSanitizer's heap, or no transparent huge pages: nothing to do
    return;
  }
  REQUIRE(advised);
  // 8 MiB is above glibc's default mmap threshold: with the settings it comes from the heap.
  auto block = std::make_unique<char[]>(8 << 20);
  block[0] = 1;
  CHECK(reinterpret_cast<std::uintptr_t>(block.get()) < reinterpret_cast<std::uintptr_t>(::sbrk(0)));
  const std::string flags = flagsOfMapping(block.get() + (4 << 20));
  INFO(flags);
  CHECK(flags.find(" hg") != std::string::npos);
}
