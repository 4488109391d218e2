// Built twice (twin_a, twin_b): both register greeter 'twin', to test duplicate detection.
#include "ffmpc/plugin/abi.hpp"
#include "greeter.hpp"

namespace {

class Twin final : public ffmpc::test::Greeter {
 public:
  std::string greet() const override { return FFMPC_PLUGIN_NAME; }
};

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::test::Greeter>(
      "twin", [](std::string_view) -> ffmpc::Result<std::unique_ptr<ffmpc::test::Greeter>> {
        return std::make_unique<Twin>();
      });
}

}  // namespace

FFMPC_PLUGIN("0.0.1", register_factories)
