#pragma once
// Counts heap allocations of the test binary that includes allocation_counter.cpp (it replaces
// the global operator new). Use: reset, run the code under test, read. It also keeps the bytes
// held (malloc_usable_size of the live blocks, so allocator rounding included): the difference of
// two readings is what the code in between kept.
#include <cstddef>

namespace ffmpc::test {

void reset_allocation_count();
[[nodiscard]] std::size_t allocation_count();
[[nodiscard]] std::size_t live_bytes();

}  // namespace ffmpc::test
