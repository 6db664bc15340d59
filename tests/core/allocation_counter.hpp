#pragma once
// Counts heap allocations of the whole test program, for the "nothing is allocated inside a step"
// tests. Include from exactly one source file of a test executable (it replaces the global
// operator new and delete). Replacing them with malloc/free is the standard way to count heap
// use; GCC's -Wmismatched-new-delete does not see that both are replaced and warns at the call
// sites of free(): silenced here only.
#include <atomic>
#include <cstdlib>
#include <new>

#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
inline std::atomic<long> g_allocations{0};
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
