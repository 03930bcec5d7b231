#pragma once
// Counts heap allocations while a CountAllocations object is alive on the calling thread: every
// operator new (plain and aligned) and, with glibc and without AddressSanitizer, every C-level
// allocation too (malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign). Link the
// `allocation_counter` library into a test binary of its own: it replaces the global operator
// new and delete and interposes the C allocator.

namespace wabench::test {

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  /// Allocations seen since construction.
  long count() const;
  /// True when the C allocator is counted (glibc, no AddressSanitizer).
  static bool counts_c_allocator();

 private:
  long start_;
};

}  // namespace wabench::test
