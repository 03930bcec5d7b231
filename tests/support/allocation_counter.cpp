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

void count_one() {
  if (t_depth > 0) ++t_allocations;
}
}  // namespace

// glibc lets a program interpose the C allocator; forwarding to its __libc_* functions keeps one
// heap. Every C-level allocation is counted (malloc, calloc, realloc, posix_memalign,
// aligned_alloc, memalign), and so is everything built on them (operator new, Eigen's aligned
// allocations). AddressSanitizer owns malloc itself: there only operator new is counted.
#if defined(__GLIBC__) && !defined(__SANITIZE_ADDRESS__)
#define WABENCH_COUNT_C_ALLOCATOR 1
extern "C" {
void* __libc_malloc(std::size_t size) noexcept;                       // NOLINT: glibc's own
void* __libc_calloc(std::size_t n, std::size_t size) noexcept;        // NOLINT
void* __libc_realloc(void* p, std::size_t size) noexcept;             // NOLINT
void* __libc_memalign(std::size_t align, std::size_t size) noexcept;  // NOLINT

void* malloc(std::size_t size) noexcept {
  count_one();
  return __libc_malloc(size);
}
void* calloc(std::size_t n, std::size_t size) noexcept {
  count_one();
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_one();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t align, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(align, size);
}
void* aligned_alloc(std::size_t align, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(align, size);
}
int posix_memalign(void** out, std::size_t align, std::size_t size) noexcept {
  count_one();
  if (align < sizeof(void*) || (align & (align - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(align, size);
  if (p == nullptr && size != 0) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}
#else
#define WABENCH_COUNT_C_ALLOCATOR 0
#endif

namespace {
// operator new counts itself only where the C allocator is not interposed (it ends in malloc).
void* counted_new(std::size_t size) {
  if (!WABENCH_COUNT_C_ALLOCATOR) count_one();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* counted_aligned_new(std::size_t size, std::align_val_t align) {
  if (!WABENCH_COUNT_C_ALLOCATOR) count_one();
  void* p = nullptr;
  const auto a = static_cast<std::size_t>(align);
  if (posix_memalign(&p, a < sizeof(void*) ? sizeof(void*) : a, size == 0 ? 1 : size) == 0)
    return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  return counted_new(size);
}
void* operator new[](std::size_t size) {
  return counted_new(size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  return counted_aligned_new(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return counted_aligned_new(size, align);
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
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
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
bool CountAllocations::counts_c_allocator() {
  return WABENCH_COUNT_C_ALLOCATOR != 0;
}

}  // namespace wabench::test
