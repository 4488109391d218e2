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
//
// The descriptor records what the plugin was compiled with that must match the framework: the
// instruction sets Eigen vectorizes with and Eigen's alignment (they decide the layout of every
// fixed-size Eigen type passed across the boundary); the loader refuses a mismatch.

#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "ffmpc/plugin/registry.hpp"

namespace ffmpc::plugin {

// Bump whenever Descriptor, Registry or any registered interface changes incompatibly, and say
// what changed in the loader's abi_changes (docs/architecture.md has the migration notes).
inline constexpr std::uint32_t abi_version = 4;
inline constexpr std::string_view entry_symbol = "ffmpc_plugin_descriptor";
// The framework version the code was compiled against (set by CMake).
inline constexpr const char* framework_version = FFMPC_VERSION;

// clang-format off
// The instruction sets Eigen vectorizes with in the including code, e.g. " SSE2 SSE3 ... AVX2"
// (internal linkage: each plugin and the framework keep their own).
constexpr const char* eigen_simd_in_use = ""
#ifdef EIGEN_VECTORIZE_SSE2
    " SSE2"
#endif
#ifdef EIGEN_VECTORIZE_SSE3
    " SSE3"
#endif
#ifdef EIGEN_VECTORIZE_SSSE3
    " SSSE3"
#endif
#ifdef EIGEN_VECTORIZE_SSE4_1
    " SSE4_1"
#endif
#ifdef EIGEN_VECTORIZE_SSE4_2
    " SSE4_2"
#endif
#ifdef EIGEN_VECTORIZE_AVX
    " AVX"
#endif
#ifdef EIGEN_VECTORIZE_FMA
    " FMA"
#endif
#ifdef EIGEN_VECTORIZE_AVX2
    " AVX2"
#endif
#ifdef EIGEN_VECTORIZE_AVX512
    " AVX512"
#endif
#ifdef EIGEN_VECTORIZE_AVX512DQ
    " AVX512DQ"
#endif
#ifdef EIGEN_VECTORIZE_AVX512BF16
    " AVX512BF16"
#endif
#ifdef EIGEN_VECTORIZE_AVX512ER
    " AVX512ER"
#endif
#ifdef EIGEN_VECTORIZE_NEON
    " NEON"
#endif
#ifdef EIGEN_VECTORIZE_SVE
    " SVE"
#endif
#ifdef EIGEN_VECTORIZE_ALTIVEC
    " ALTIVEC"
#endif
#ifdef EIGEN_VECTORIZE_VSX
    " VSX"
#endif
#ifdef EIGEN_VECTORIZE_ZVECTOR
    " ZVECTOR"
#endif
#ifdef EIGEN_VECTORIZE_MSA
    " MSA"
#endif
    ;
// clang-format on

// How code was compiled, as far as the layout of Eigen types goes.
struct BuildAbi {
  const char* simd;  // eigen_simd_in_use
  std::uint32_t max_align_bytes;
  std::uint32_t max_static_align_bytes;
};

// The including code's BuildAbi (a macro, so that it is evaluated with the includer's flags).
#define FFMPC_THIS_BUILD_ABI                                                                \
  ::ffmpc::plugin::BuildAbi {                                                               \
    ::ffmpc::plugin::eigen_simd_in_use, EIGEN_MAX_ALIGN_BYTES, EIGEN_MAX_STATIC_ALIGN_BYTES \
  }

struct Descriptor {
  std::uint32_t abi_version;  // first, always: the loader reads it before anything else
  const char* name;           // must match the file name ffmpc_plugin_<name>.so
  const char* version;        // the plugin's own version
  const char* framework_version;
  BuildAbi build;
  void (*register_factories)(Registry& registry);
};

using EntryPoint = const Descriptor* (*)();

}  // namespace ffmpc::plugin

#define FFMPC_PLUGIN(plugin_version, register_function)                                \
  extern "C" __attribute__((visibility("default"))) const ::ffmpc::plugin::Descriptor* \
  ffmpc_plugin_descriptor() {                                                          \
    static const ::ffmpc::plugin::Descriptor descriptor{                               \
        ::ffmpc::plugin::abi_version,       FFMPC_PLUGIN_NAME,    plugin_version,      \
        ::ffmpc::plugin::framework_version, FFMPC_THIS_BUILD_ABI, &register_function}; \
    return &descriptor;                                                                \
  }
