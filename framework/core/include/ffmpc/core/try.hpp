#pragma once
// FFMPC_TRY: pass a Result's error up, or take its value.

#include <expected>
#include <utility>

#include "ffmpc/core/error.hpp"

namespace ffmpc {

namespace detail {
template <class T>
T try_value(std::expected<T, Error>&& r) {
  return std::move(*r);
}
inline void try_value(std::expected<void, Error>&&) {}
}  // namespace detail

// `const double k = FFMPC_TRY(view.get_double("k"));`: the value of a Result, or its error
// returned from the enclosing function (which returns a Result or a Status). A GNU statement
// expression (g++ and clang); __extension__ keeps -Wpedantic quiet about it.
#define FFMPC_TRY(...)                                                             \
  __extension__({                                                                  \
    auto ffmpc_try_result = (__VA_ARGS__);                                         \
    if (!ffmpc_try_result) {                                                       \
      return std::unexpected<::ffmpc::Error>(std::move(ffmpc_try_result.error())); \
    }                                                                              \
    ::ffmpc::detail::try_value(std::move(ffmpc_try_result));                       \
  })

}  // namespace ffmpc
