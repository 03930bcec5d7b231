#pragma once
// Counts heap allocations made through global operator new while a CountAllocations object is
// alive on the calling thread. Link the `allocation_counter` library into a test binary of its
// own: it replaces the global operator new and delete.

namespace wabench::test {

class CountAllocations {
 public:
  CountAllocations();
  ~CountAllocations();
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

  /// Allocations seen since construction.
  long count() const;

 private:
  long start_;
};

}  // namespace wabench::test
