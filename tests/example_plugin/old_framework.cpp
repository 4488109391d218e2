// A well-formed plugin that claims to be built against another ffmpc minor version.
#include "ffmpc/plugin/abi.hpp"

namespace {

void register_factories(ffmpc::plugin::Registry&) {}

}  // namespace

extern "C" __attribute__((visibility("default"))) const ffmpc::plugin::Descriptor*
ffmpc_plugin_descriptor() {
  static const ffmpc::plugin::Descriptor descriptor{
      ffmpc::plugin::abi_version, FFMPC_PLUGIN_NAME,  "0.0.1", "99.0.0",
      FFMPC_THIS_BUILD_ABI,       &register_factories};
  return &descriptor;
}
