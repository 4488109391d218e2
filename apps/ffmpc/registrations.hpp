#pragma once
// The lists filled by the *Registration objects (internal to the ffmpc command).

#include <utility>
#include <vector>

#include "commands.hpp"

namespace ffmpc::app {

std::vector<std::pair<int, AddCommand>>& registered_commands();
std::vector<ConfigValidator>& registered_validators();
std::vector<RegisterBuiltins>& registered_builtins();

}  // namespace ffmpc::app
