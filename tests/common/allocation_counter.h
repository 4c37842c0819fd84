#pragma once
// Counts heap allocations for the no-allocation tests of the hot paths:
// replaces the global operator new of the test executable, and counts the
// calls made on this thread while g_counting is true.
//
// Include it in exactly one source file of an executable (it defines the
// replacement operators).

#include <cstdlib>
#include <new>

inline thread_local bool g_counting = false;
inline thread_local long g_allocations = 0;

void* operator new(std::size_t size) {
  if (g_counting) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
