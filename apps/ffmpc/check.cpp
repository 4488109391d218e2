// `ffmpc check CONFIG`: validate a whole config and load the plugins it needs; run nothing.
// `--derivatives`: also check the derivatives of every piece the config builds (the formulation's
// dynamics, its contact model, each cost term, a running and the terminal node) against central
// differences, at points around the config's initial state (ffmpc/testing/derivatives.hpp).
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>

#include "commands.hpp"
#include "ffmpc/mpc/build_controller.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "ffmpc/split/split_loop.hpp"
#include "ffmpc/testing/derivatives.hpp"

namespace ffmpc::app {
namespace {

struct CheckOptions {
  std::string config;
  std::vector<std::string> overrides;
  bool derivatives = false;
  double tolerance = 1e-5;
  int points = 3;
};

void print(const std::string& text) {
  std::fwrite(text.data(), 1, text.size(), stdout);
}

// The contact model the config names in [controller.contact] `model`, built alone for its own
// check (the formulation's dynamics check covers it chained through the kinematics too).
Result<std::unique_ptr<mpc::ContactModel>> configured_contact_model(
    const Session& session, const mpc::Formulation& formulation, std::string& name) {
  auto controller = session.config.root().table("controller");
  if (!controller) return std::unexpected(std::move(controller.error()));
  auto contact = controller->optional_table("contact");
  if (!contact) return std::unexpected(std::move(contact.error()));
  if (!*contact || !(*contact)->has("model")) return std::unique_ptr<mpc::ContactModel>{};
  auto model = (*contact)->get_string("model", "");
  if (!model) return std::unexpected(std::move(model.error()));
  name = *model;
  return session.registry.create<mpc::ContactModel>(
      name, mpc::ContactModelContext{formulation.contact()}, **contact);
}

Result<testing::DerivativeReport> check_derivatives(const Session& session,
                                                    const CheckOptions& options) {
  // The controller alone: no plant is built.
  const ConfigView root = session.config.root();
  auto robot_table = root.table("robot");
  if (!robot_table) return std::unexpected(std::move(robot_table.error()));
  auto robot = multibody::read_robot(*robot_table);
  if (!robot) return std::unexpected(std::move(robot.error()));
  auto built = mpc::build_controller(root, session.registry, *robot);
  if (!built) return std::unexpected(std::move(built.error()));
  const mpc::Controller& controller = **built;
  const mpc::Formulation& formulation = controller.formulation();

  // Around the initial state, out of contact and in contact 2 cm deep below the contact point.
  auto fdata = formulation.make_data();
  const ocp::ContactMode free{};
  Eigen::VectorXd x0(formulation.nx());
  const Eigen::VectorXd tau0 = Eigen::VectorXd::Zero(robot->model->nv);
  formulation.measurement_to_state(*fdata, {robot->q0, robot->v0, tau0, Eigen::Vector3d::Zero()},
                                   free, x0);
  const ocp::ContactMode pressing{
      true, formulation.contact_position(*fdata, x0) + Eigen::Vector3d(0.0, 0.0, 0.02)};
  Eigen::VectorXd u0(formulation.nu());
  formulation.initial_control(*fdata, x0, pressing, Eigen::Vector3d(0.0, 0.0, 50.0), u0);
  const std::vector<ocp::ContactMode> modes{free, pressing};
  const auto points = testing::random_points(x0, u0, modes, {options.points, 1, 0.005});

  testing::DerivativeReport report;
  const ocp::Dynamics& dynamics = *formulation.dynamics();
  report.append(testing::check_dynamics(dynamics, points),
                fmt::format("formulation '{}': ", formulation.name()));
  std::string model_name;
  auto model = configured_contact_model(session, formulation, model_name);
  if (!model) return std::unexpected(std::move(model.error()));
  if (*model) {
    // Kinematics of a contact pressed 2 cm deep, moving and accelerating a little.
    mpc::ContactKinematics center;
    center.deflection = Eigen::Vector3d(0.0, 0.0, -0.02);
    const auto contact_points = testing::random_contact_points(
        (*model)->dim(), center, Eigen::Vector3d(0.005, 0.05, 0.5), 50.0, 2 * options.points, 1);
    report.append(testing::check_contact_model(**model, contact_points),
                  fmt::format("contact model '{}': ", model_name));
  }
  const ocp::Problem& problem = controller.problem();
  const ocp::Action& running = problem.running(0);
  for (std::size_t i = 0; i < running.cost_count(); ++i) {
    report.append(testing::check_cost(running.cost(i), dynamics, points),
                  fmt::format("cost '{}': ", running.cost_name(i)));
  }
  for (const ocp::Action* node : {&running, &problem.terminal()}) {
    const auto copy = node->clone(node->terminal());
    report.append(testing::check_action(*copy, points),
                  node->terminal() ? "terminal node: " : "running node: ");
  }
  return report;
}

// The transport `ffmpc plant` and `ffmpc controller` would use with this config, so that a run
// on domain 0 or on every network interface is seen before it starts.
Result<std::string> transport_line(const ConfigView& root) {
  auto split = split::read_split_settings(root, "");
  if (!split) return std::unexpected(std::move(split.error()));
  const transport::TransportSettings& t = split->transport;
  std::string cyclone = t.cyclone_config;
  if (cyclone.empty()) {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    cyclone = uri && *uri ? fmt::format("CYCLONEDDS_URI = {}", uri)
                          : "Cyclone's default (CYCLONEDDS_URI unset: every interface, multicast)";
  }
  return fmt::format(
      "transport: {} mode, DDS domain {}, topics '{}*', Cyclone config {}{}\n{}",
      transport::to_string(t.mode), t.domain, t.topic_prefix, cyclone,
      root.has("transport") ? "" : " (the defaults: the config has no [transport])",
      t.security ? fmt::format("transport: {}, permissions {}\n", transport::describe(*t.security),
                               t.security->permissions.string())
                 : "transport: DDS Security off (no [transport.security])\n");
}

int run_check(const CheckOptions& options) {
  auto session = open_checked_session(options.config, options.overrides);
  if (!session) return session.error();
  std::size_t loaded = 0;
  for (const plugin::PluginInfo& p : session->plugins) loaded += p.shadowed ? 0 : 1;
  if (options.derivatives) {
    auto checked = check_derivatives(*session, options);
    if (!checked) return report(checked.error());
    print(checked->to_string(options.tolerance));
    const auto failed = checked->over(options.tolerance);
    if (!failed.empty()) {
      std::string blocks;
      for (const testing::BlockError& b : failed) {
        blocks += fmt::format("{}{}", blocks.empty() ? "" : ", ", b.block);
      }
      return report(
          Error(ErrorKind::runtime,
                fmt::format("derivatives over the tolerance {:.1e}: {}", options.tolerance, blocks))
              .at(options.config));
    }
  }
  auto transport = transport_line(session->config.root());
  if (!transport) return report(transport.error());
  print(*transport);
  print(fmt::format("{}: ok ({} plugin{} loaded{})\n", options.config, loaded,
                    loaded == 1 ? "" : "s", options.derivatives ? ", derivatives checked" : ""));
  return 0;
}

void add_check_command(CLI::App& app, Context& ctx) {
  auto options = std::make_shared<CheckOptions>();
  CLI::App* cmd = app.add_subcommand(
      "check",
      "Validate a config (unknown keys, types, ranges, plugins it names) without running it");
  add_config_argument(*cmd, options->config);
  add_set_option(*cmd, options->overrides);
  cmd->add_flag("--derivatives", options->derivatives,
                "Check every derivative of the pieces the config builds against central "
                "differences; exit 1 naming the blocks over the tolerance");
  cmd->add_option("--tolerance", options->tolerance,
                  "Largest error of a block, relative to max(1, its largest entry)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--points", options->points, "Points per contact mode (out of, in contact)")
      ->check(CLI::Range(1, 100));
  cmd->callback([&ctx, options] { ctx.exit_code = run_check(*options); });
}

const CommandRegistration registration{20, add_check_command};

}  // namespace
}  // namespace ffmpc::app
