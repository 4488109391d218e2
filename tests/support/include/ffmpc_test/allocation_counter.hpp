#pragma once
// Counts heap allocations of the test binary that includes allocation_counter.cpp (it replaces
// the global operator new). Use: reset, run the code under test, read.
#include <cstddef>

namespace ffmpc::test {

void reset_allocation_count();
[[nodiscard]] std::size_t allocation_count();

}  // namespace ffmpc::test
