#pragma once
// The plugin ABI: a plugin is a shared object `ffmpc_plugin_<name>.so` exporting one C symbol,
// `ffmpc_plugin_descriptor`, that returns a Descriptor. Plugin authors write
//
//   namespace {
//   void register_factories(ffmpc::plugin::Registry& registry) {
//     registry.add<ffmpc::ocp::Cost>("my_cost", make_my_cost);
//   }
//   }  // namespace
//   FFMPC_PLUGIN("1.0.0", register_factories)
//
// and build with ffmpc_add_plugin(<name> ...), which defines FFMPC_PLUGIN_NAME.

#include <cstdint>
#include <string_view>

#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::plugin {

// Bump whenever Descriptor, Registry or any registered interface changes incompatibly.
inline constexpr std::uint32_t abi_version = 1;
inline constexpr std::string_view entry_symbol = "ffmpc_plugin_descriptor";
// The framework version the code was compiled against (set by CMake).
inline constexpr const char* framework_version = FFMPC_VERSION;

struct Descriptor {
  std::uint32_t abi_version;  // first, always: the loader reads it before anything else
  const char* name;           // must match the file name ffmpc_plugin_<name>.so
  const char* version;        // the plugin's own version
  const char* framework_version;
  void (*register_factories)(Registry& registry);
};

using EntryPoint = const Descriptor* (*)();

}  // namespace ffmpc::plugin

#define FFMPC_PLUGIN(plugin_version, register_function)                                \
  extern "C" __attribute__((visibility("default"))) const ::ffmpc::plugin::Descriptor* \
  ffmpc_plugin_descriptor() {                                                          \
    static const ::ffmpc::plugin::Descriptor descriptor{                               \
        ::ffmpc::plugin::abi_version, FFMPC_PLUGIN_NAME, plugin_version,               \
        ::ffmpc::plugin::framework_version, &register_function};                       \
    return &descriptor;                                                                \
  }
