// The labseq program's heap: the main heap reserved up front and advised for transparent huge
// pages. A database keeps every file's tree (about 280 bytes a line), and on a virtual machine a
// first touch of a 4 KiB page costs about 11 us: a cold `labseq lint` of 200,000 lines spent three
// quarters of its time in page faults. With 2 MiB pages it takes a fifth of that, and the warm
// runs gain too (fewer TLB misses). Only the program does this; a host embedding the library keeps
// its own allocator settings.
#pragma once

#include <cstddef>

namespace labseq::cli {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kGlibcHeap = false;  // AddressSanitizer replaces malloc: its heap is not glibc's
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kGlibcHeap = false;
#else
inline constexpr bool kGlibcHeap = true;
#endif
#else
inline constexpr bool kGlibcHeap = true;
#endif

// The kernel has transparent huge pages switched on (madvise or always).
bool transparentHugePagesOn();

// Reserves `bytes` of address space at the top of glibc's main heap (no memory is committed until
// touched), advises it for huge pages and keeps glibc from trimming it, so that later allocations
// up to 32 MiB each come from it. False when the kernel has transparent huge pages switched off,
// the heap could not be grown in place, or AddressSanitizer owns the heap; it then works as before.
// A process that later calls mlockall() commits the whole reserve: do not use it there.
bool useHugePageHeap(std::size_t bytes = std::size_t{256} << 20);

}  // namespace labseq::cli
