#pragma once
// The problem builders of tests/support have no test to fail: a builder that cannot build its
// problem says why and aborts.
#include <cstdlib>
#include <iostream>
#include <type_traits>

#include "ffmpc/core/error.hpp"

namespace ffmpc::test {

template <class T>
T value_or_abort(Result<T> r) {
  if (!r) {
    std::cerr << r.error().to_string() << "\n";
    std::abort();
  }
  if constexpr (!std::is_void_v<T>) return std::move(*r);
}

}  // namespace ffmpc::test
