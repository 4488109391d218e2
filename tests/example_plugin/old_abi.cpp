// A plugin of plugin ABI version 1, whose descriptor had no build record: the loader must read
// its version only and refuse it, saying what changed since.
#include <cstdint>

namespace {

struct DescriptorV1 {
  std::uint32_t abi_version;
  const char* name;
  const char* version;
  const char* framework_version;
  void (*register_factories)(void* registry);
};

void register_factories(void*) {}

}  // namespace

extern "C" __attribute__((visibility("default"))) const DescriptorV1* ffmpc_plugin_descriptor() {
  static const DescriptorV1 descriptor{1, FFMPC_PLUGIN_NAME, "0.0.1", "0.1.0", &register_factories};
  return &descriptor;
}
