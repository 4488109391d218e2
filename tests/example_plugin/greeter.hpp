#pragma once
// A toy interface for the loader tests: a real interface (Cost, Formulation, ...) has the same
// shape: a kind, a Factory type, virtual functions.

#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "ffmpc/core/error.hpp"

namespace ffmpc::test {

class Greeter {
 public:
  static constexpr std::string_view plugin_kind = "greeter";
  using Factory = std::function<Result<std::unique_ptr<Greeter>>(std::string_view who)>;

  virtual ~Greeter() = default;
  [[nodiscard]] virtual std::string greet() const = 0;
};

}  // namespace ffmpc::test
