// A plugin built for another plugin ABI version: the loader must refuse it before calling it.
#include "ffmpc/plugin/abi.hpp"

namespace {

void register_factories(ffmpc::plugin::Registry&) {}

}  // namespace

extern "C" __attribute__((visibility("default"))) const ffmpc::plugin::Descriptor*
ffmpc_plugin_descriptor() {
  static const ffmpc::plugin::Descriptor descriptor{
      ffmpc::plugin::abi_version + 998, FFMPC_PLUGIN_NAME,    "0.0.1",
      ffmpc::plugin::framework_version, FFMPC_THIS_BUILD_ABI, &register_factories};
  return &descriptor;
}
