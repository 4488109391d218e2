#include "split_loop.hpp"

#include "commands.hpp"

namespace ffmpc::app {

Result<SplitSettings> read_split_settings(const ConfigView& root, const std::string& mode) {
  SplitSettings out;
  auto table = root.optional_table("transport");
  if (!table) return std::unexpected(table.error());
  if (table->has_value()) {
    const ConfigView& t = **table;
    auto settings = transport::read_transport_settings(t);
    if (!settings) return std::unexpected(settings.error());
    out.transport = std::move(*settings);
    auto damping = t.get_double("safe_damping", out.safe_damping, non_negative());
    if (!damping) return std::unexpected(damping.error());
    out.safe_damping = *damping;
    auto connect = t.get_double("connect_timeout_s", out.connect_timeout_s, positive());
    if (!connect) return std::unexpected(connect.error());
    out.connect_timeout_s = *connect;
  }
  if (!mode.empty()) {
    auto m = transport::parse_mode(mode);
    if (!m) return std::unexpected(m.error().note("in the option --mode"));
    out.transport.mode = *m;
  }
  if (auto s = transport::validate(out.transport); !s) return std::unexpected(s.error());
  return out;
}

transport::RobotDims robot_dims(const experiment::Experiment& e) {
  return transport::RobotDims{e.nq(), e.nv(), e.nv(), 3};
}

namespace {
// `ffmpc check` (and every checked session) reads [transport], so its keys count as read.
const ValidatorRegistration validator{ConfigValidator{
    "the transport", {"transport"}, [](const ConfigView& root, const plugin::Registry&) -> Status {
      if (!root.has("transport")) return {};
      auto s = read_split_settings(root, "");
      if (!s) return std::unexpected(std::move(s.error()));
      return {};
    }}};
}  // namespace

}  // namespace ffmpc::app
