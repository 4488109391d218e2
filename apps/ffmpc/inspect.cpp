// `ffmpc inspect --urdf FILE [--lock A7=0 ...] [--frame NAME] [--q ...] [--v ...] [--tau ...]
// [--json]`: what a user runs to see that a URDF loads as expected. Prints the model summary and,
// at the given state (zeros by default), M, h, g, the ABA acceleration and the frame's placement
// and LOCAL_WORLD_ALIGNED Jacobian. Rigid-body terms only: URDF damping and friction are listed
// but not added. With --lock, the vectors are the reduced model's.
#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/multibody/multibody.hpp"

namespace ffmpc::app {
namespace {

namespace mb = ffmpc::multibody;

struct InspectOptions {
  std::string urdf;
  std::vector<std::string> locks;
  std::string frame;
  std::string q, v, tau;
  bool json = false;
};

Result<double> parse_number(std::string_view text, std::string_view what) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  double x = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || end != text.data() + text.size()) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("{}: '{}' is not a number", what, std::string(text)));
  }
  if (!std::isfinite(x)) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("{}: '{}' is not a finite number", what, std::string(text)));
  }
  return x;
}

// "v1,v2,..." of exactly n finite numbers (empty text = zeros).
Result<Eigen::VectorXd> parse_vector(const std::string& text, std::size_t n,
                                     std::string_view option) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (text.empty()) return out;
  std::vector<double> values;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string_view item(text.data() + start,
                                (comma == std::string::npos ? text.size() : comma) - start);
    Result<double> x = parse_number(item, option);
    if (!x) return std::unexpected(x.error());
    values.push_back(*x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != n) {
    return fail(
        ErrorKind::invalid_argument,
        fmt::format("{}: expected {} values (nv of the model), got {}", option, n, values.size()));
  }
  for (std::size_t i = 0; i < n; ++i) out[static_cast<Eigen::Index>(i)] = values[i];
  return out;
}

Result<mb::LockedJoints> parse_locks(const std::vector<std::string>& locks) {
  mb::LockedJoints out;
  for (const std::string& l : locks) {
    const std::size_t eq = l.find('=');
    if (eq == std::string::npos || eq == 0) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("--lock: expected JOINT=VALUE (e.g. A7=0), got '{}'", l));
    }
    Result<double> x = parse_number(std::string_view(l).substr(eq + 1), "--lock " + l);
    if (!x) return std::unexpected(x.error());
    out[l.substr(0, eq)] = *x;
  }
  return out;
}

// Shortest representation that reads back to the same double ("full precision").
std::string num(double x) {
  if (!std::isfinite(x)) return x > 0 ? "inf" : (x < 0 ? "-inf" : "nan");
  return fmt::format("{}", x);
}
template <class Vec>
Json json_vector(const Vec& v) {
  Json out = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

template <class Mat>
Json json_rows(const Mat& m) {
  Json out = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    out.push_back(json_vector(Eigen::VectorXd(m.row(r).transpose())));
  }
  return out;
}

template <class Mat>
std::string text_matrix(const Mat& m, const std::string& indent) {
  std::string s;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    s += indent;
    for (Eigen::Index c = 0; c < m.cols(); ++c) s += fmt::format("{:>24}", num(m(r, c)));
    s += "\n";
  }
  return s;
}

template <class Vec>
std::string text_vector(const Vec& v) {
  std::string s = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + num(v[i]);
  return s + "]";
}

const char* type_name(mb::JointType t) {
  switch (t) {
    case mb::JointType::revolute: return "revolute";
    case mb::JointType::continuous: return "continuous";
    case mb::JointType::prismatic: return "prismatic";
  }
  return "?";
}

int run_inspect(const InspectOptions& o) {
  Result<mb::LockedJoints> locks = parse_locks(o.locks);
  if (!locks) return report(locks.error());
  Result<mb::Model> loaded = mb::load_urdf(o.urdf, *locks);
  if (!loaded) return report(loaded.error());
  const mb::Model& model = *loaded;
  const std::string reduced = locks->empty() ? "" : " reduced";
  auto vec = [&](const std::string& text, const char* option) {
    Result<Eigen::VectorXd> r = parse_vector(text, model.nv, option);
    if (!r && !reduced.empty()) r.error().note("the vectors are those of the reduced model");
    return r;
  };
  Result<Eigen::VectorXd> q = vec(o.q, "--q");
  if (!q) return report(q.error());
  Result<Eigen::VectorXd> v = vec(o.v, "--v");
  if (!v) return report(v.error());
  Result<Eigen::VectorXd> tau = vec(o.tau, "--tau");
  if (!tau) return report(tau.error());
  // Default frame: the last one of the model (the tip of the last link).
  mb::FrameId frame{model.nframes() - 1};
  if (!o.frame.empty()) {
    Result<mb::FrameId> f = model.frame_id(o.frame);
    if (!f) return report(f.error());
    frame = *f;
  }

  mb::Data data(model);
  const Eigen::MatrixXd M = mb::crba(model, data, *q);
  const Eigen::VectorXd h = mb::nonlinear_effects(model, data, *q, *v);
  const Eigen::VectorXd g = mb::compute_generalized_gravity(model, data, *q);
  const Eigen::VectorXd ddq = mb::aba(model, data, *q, *v, *tau);
  mb::compute_joint_jacobians(model, data, *q);
  const mb::SE3& oMf = mb::update_frame_placement(model, data, frame);
  Eigen::MatrixXd J(6, model.nv);
  mb::frame_jacobian(model, data, frame, mb::ReferenceFrame::local_world_aligned, J);
  const std::string& frame_name = model.frame(frame).name;

  std::string out;
  if (o.json) {
    Json names = Json::array();
    for (std::size_t i = 1; i < model.njoints(); ++i) names.push_back(model.joints[i].name);
    Json frames = Json::array();
    for (std::size_t i = 0; i < model.nframes(); ++i) frames.push_back(model.frames[i].name);
    const Json json = {{"model", model.name},
                       {"nq", model.nq},
                       {"nv", model.nv},
                       {"joint_names", std::move(names)},
                       {"total_mass", model.total_mass()},
                       {"lower_position_limit", json_vector(model.lower_position_limit)},
                       {"upper_position_limit", json_vector(model.upper_position_limit)},
                       {"velocity_limit", json_vector(model.velocity_limit)},
                       {"effort_limit", json_vector(model.effort_limit)},
                       {"damping", json_vector(model.damping)},
                       {"friction", json_vector(model.friction)},
                       {"frames", std::move(frames)},
                       {"q", json_vector(*q)},
                       {"v", json_vector(*v)},
                       {"tau", json_vector(*tau)},
                       {"mass_matrix", json_rows(M)},
                       {"nonlinear_effects", json_vector(h)},
                       {"gravity", json_vector(g)},
                       {"aba", json_vector(ddq)},
                       {"frame",
                        {{"name", frame_name},
                         {"translation", json_vector(oMf.translation)},
                         {"rotation", json_rows(oMf.rotation)},
                         {"jacobian", json_rows(J)}}}};
    out = dump_json(json) + '\n';
  } else {
    out += fmt::format("model '{}' from {}\n", model.name, o.urdf);
    if (!locks->empty()) {
      out += "locked joints:";
      for (const auto& [name, value] : *locks) out += fmt::format(" {} = {}", name, num(value));
      out += "\n";
    }
    out += fmt::format("nq = {}, nv = {}, total mass = {} kg, gravity = {}\n", model.nq, model.nv,
                       num(model.total_mass()), text_vector(model.gravity));
    out +=
        fmt::format("joints:\n  {:<3} {:<12} {:<11} {:>10} {:>10} {:>12} {:>10} {:>8} {:>8}\n", "#",
                    "name", "type", "lower", "upper", "velocity", "effort", "damping", "friction");
    for (std::size_t i = 1; i < model.njoints(); ++i) {
      const auto k = static_cast<Eigen::Index>(i - 1);
      out += fmt::format("  {:<3} {:<12} {:<11} {:>10} {:>10} {:>12} {:>10} {:>8} {:>8}\n", k,
                         model.joints[i].name, type_name(model.joints[i].type),
                         num(model.lower_position_limit[k]), num(model.upper_position_limit[k]),
                         num(model.velocity_limit[k]), num(model.effort_limit[k]),
                         num(model.damping[k]), num(model.friction[k]));
    }
    out += fmt::format("frames ({}):", model.nframes());
    for (const mb::Frame& f : model.frames) out += " " + f.name;
    out += "\n";
    out += fmt::format("state:\n  q   = {}\n  v   = {}\n  tau = {}\n", text_vector(*q),
                       text_vector(*v), text_vector(*tau));
    out += "mass matrix M(q):\n" + text_matrix(M, "  ");
    out += fmt::format("nonlinear effects h(q, v) = {}\n", text_vector(h));
    out += fmt::format("gravity g(q) = {}\n", text_vector(g));
    out += fmt::format("ABA acceleration M⁻¹(tau - h) = {}\n", text_vector(ddq));
    out += fmt::format("frame '{}':\n  translation = {}\n  rotation =\n", frame_name,
                       text_vector(oMf.translation));
    out += text_matrix(oMf.rotation, "    ");
    out += "  jacobian (LOCAL_WORLD_ALIGNED, rows: linear then angular) =\n";
    out += text_matrix(J, "    ");
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}

void add_inspect_command(CLI::App& app, Context& ctx) {
  auto o = std::make_shared<InspectOptions>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "Load a URDF and print the model, its dynamics terms at a state and a frame");
  cmd->add_option("--urdf", o->urdf, "Robot description (URDF)")->required();
  cmd->add_option("--lock", o->locks, "Lock a joint at a value: NAME=VALUE (repeatable)");
  cmd->add_option("--frame", o->frame, "Frame to report (default: the last frame)");
  cmd->add_option("--q", o->q, "Joint positions v1,v2,... (default zeros)");
  cmd->add_option("--v", o->v, "Joint velocities (default zeros)");
  cmd->add_option("--tau", o->tau, "Joint torques for ABA (default zeros)");
  cmd->add_flag("--json", o->json, "Print JSON instead of text");
  cmd->callback([&ctx, o] { ctx.exit_code = run_inspect(*o); });
}

const CommandRegistration registration{50, add_inspect_command};

}  // namespace
}  // namespace ffmpc::app
