// The global allocation functions replaced for test_linktrack, counting every allocation (a
// translation unit of their own, so that the compiler does not see through them at call sites).
#include <cstdint>
#include <cstdlib>
#include <new>

uint64_t g_linktrack_test_allocations = 0;

void* operator new(std::size_t n) {
  ++g_linktrack_test_allocations;
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
