// A plugin that needs a symbol nothing provides: dlopen must fail and say which.
#include "ffmpc/plugin/abi.hpp"

extern "C" void ffmpc_test_symbol_that_does_not_exist();

namespace {

void register_factories(ffmpc::plugin::Registry&) {
  ffmpc_test_symbol_that_does_not_exist();
}

}  // namespace

FFMPC_PLUGIN("0.0.1", register_factories)
