#pragma once
// Counts every heap allocation of the test executable, the libraries' included (Eigen, OpenBLAS,
// operator new, roscpp): the executable's malloc / calloc / realloc win over libc's by ELF symbol
// interposition and forward to glibc's own entry points. Include it in exactly one file per executable.

#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <vector>

#include "corimp/data/matrix.h"

extern "C" void* __libc_malloc(std::size_t size);
extern "C" void* __libc_calloc(std::size_t count, std::size_t size);
extern "C" void* __libc_realloc(void* pointer, std::size_t size);

namespace corimp::test {

/// allocations since the program started (constant-initialised: malloc may run before main)
inline std::atomic<long> allocations{0};

/// the number of allocations `work()` makes
template <class Work>
long allocationsDuring(Work&& work) {
  const long before = allocations.load();
  work();
  return allocations.load() - before;
}

/// written by expectCounterSeesAllocations: a volatile write keeps the allocations it counts
inline const void* volatile allocationSink = nullptr;

/// expects the counter to see a vector's and an Eigen matrix's allocation, so a zero elsewhere means something
inline void expectCounterSeesAllocations() {
  EXPECT_GE(allocationsDuring([] {
              std::vector<int> probe(10);
              MatrixF matrix(3, 3);
              allocationSink = probe.data();
              allocationSink = matrix.data();
            }),
            2);
}

}  // namespace corimp::test

extern "C" void* malloc(std::size_t size) {
  ++corimp::test::allocations;
  return __libc_malloc(size);
}
extern "C" void* calloc(std::size_t count, std::size_t size) {
  ++corimp::test::allocations;
  return __libc_calloc(count, size);
}
extern "C" void* realloc(void* pointer, std::size_t size) {
  ++corimp::test::allocations;
  return __libc_realloc(pointer, size);
}
