#include "allocation_counter.hpp"

#include <cstdlib>
#include <new>

// These are the replacement operators themselves: pairing malloc with new and free with delete
// is their job, which GCC's -Wmismatched-new-delete cannot tell from a caller's mistake.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

namespace {
thread_local long t_allocations = 0;
thread_local int t_depth = 0;
}  // namespace

void* operator new(std::size_t size) {
  if (t_depth > 0) ++t_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace wabench::test {

CountAllocations::CountAllocations() : start_(t_allocations) {
  ++t_depth;
}
CountAllocations::~CountAllocations() {
  --t_depth;
}
long CountAllocations::count() const {
  return t_allocations - start_;
}

}  // namespace wabench::test
