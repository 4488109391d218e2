// A well-formed plugin: registers one greeter.
#include "ffmpc/plugin/abi.hpp"
#include "greeter.hpp"

namespace {

class Hello final : public ffmpc::test::Greeter {
 public:
  explicit Hello(std::string who) : who_(std::move(who)) {}
  std::string greet() const override { return "hello, " + who_; }

 private:
  std::string who_;
};

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::test::Greeter>(
      "hello", [](std::string_view who) -> ffmpc::Result<std::unique_ptr<ffmpc::test::Greeter>> {
        if (who.empty()) return ffmpc::fail(ffmpc::ErrorKind::invalid_argument, "nobody to greet");
        return std::make_unique<Hello>(std::string(who));
      });
}

}  // namespace

FFMPC_PLUGIN("1.2.3", register_factories)
