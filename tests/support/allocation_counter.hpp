// Counts the operator-new allocations of each thread, for the tests and benchmarks that show a
// loop allocates nothing (a helper thread, such as an in-process rig emulator, does not disturb the
// count of the thread under test). The count comes from allocation_counter.cpp, which replaces the
// global operator new and delete: link it into the program (tests/CMakeLists.txt does for
// wpg_tests, benchmarks/CMakeLists.txt for bench_mock_plate). Eigen allocates through malloc, not
// operator new: compile with EIGEN_RUNTIME_NO_MALLOC (wpg_tests is) and use
// Eigen::internal::set_is_malloc_allowed to guard those.
#pragma once

namespace wpg::testing {

/// Number of operator-new allocations the calling thread has made so far.
long allocation_count() noexcept;

}  // namespace wpg::testing
