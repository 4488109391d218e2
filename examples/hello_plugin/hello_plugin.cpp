// The smallest ffmpc plugin. A real plugin registers implementations of the framework's
// interfaces (ffmpc::ocp::Cost, ffmpc::plant::Plant, ...), whose headers declare `plugin_kind`
// and `Factory`. To stay buildable against any ffmpc, this sample brings its own interface.
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "ffmpc/plugin/abi.hpp"

namespace hello {

// An interface of kind "greeting": how the framework's own interfaces look.
class Greeting {
 public:
  static constexpr std::string_view plugin_kind = "greeting";
  using Factory = std::function<ffmpc::Result<std::unique_ptr<Greeting>>(std::string_view who)>;

  virtual ~Greeting() = default;
  [[nodiscard]] virtual std::string text() const = 0;
};

class Hello final : public Greeting {
 public:
  explicit Hello(std::string who) : who_(std::move(who)) {}
  std::string text() const override { return "hello, " + who_; }

 private:
  std::string who_;
};

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<Greeting>("hello",
                         [](std::string_view who) -> ffmpc::Result<std::unique_ptr<Greeting>> {
                           if (who.empty())
                             return ffmpc::fail(ffmpc::ErrorKind::invalid_argument, "greet whom?");
                           return std::make_unique<Hello>(std::string(who));
                         });
}

}  // namespace hello

FFMPC_PLUGIN("1.0.0", hello::register_factories)
