// Replaces the global operator new and delete with versions that count the allocations of each
// thread, for the tests and benchmarks that show a loop allocates nothing (a helper thread, such
// as an in-process rig emulator, does not disturb the count of the thread under test). Include it
// in exactly one source file of a program: a test that includes it is a program of its own, listed
// in WPG_OWN_PROGRAM_TESTS of tests/CMakeLists.txt, and so is each benchmark. Eigen
// allocates through malloc, not operator new: define EIGEN_RUNTIME_NO_MALLOC and use
// Eigen::internal::set_is_malloc_allowed to guard those.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>

namespace wpg::testing {

inline thread_local long t_allocations = 0;

/// Number of operator-new allocations the calling thread has made so far.
inline long allocation_count() noexcept {
  return t_allocations;
}

}  // namespace wpg::testing

void* operator new(std::size_t size) {
  ++wpg::testing::t_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return ::operator new(size);
}
void* operator new(std::size_t size, std::align_val_t align) {
  ++wpg::testing::t_allocations;
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a))
    return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return ::operator new(size, align);
}
// The replacement pairs malloc with free on purpose; GCC cannot see that the operators match.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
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
