// Fuzz target: a URDF's text through the model builder (multibody::parse_urdf), then, when it
// loads, through [robot] as a config reads it (multibody::read_robot with the text in place of
// robots/iiwa14_ft_shell.urdf: a lock of the first joint, the last frame as the contact frame, q0),
// and the reduced model through the algorithms the controller calls (kinematics, Jacobians, RNEA,
// CRBA, ABA and their derivatives), so that a model the builder accepts is one they can run on.
#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <string_view>

#include "ffmpc/core/config.hpp"
#include "ffmpc/multibody/multibody.hpp"
#include "ffmpc/multibody/robot_setup.hpp"
#include "fuzz_target.hpp"

namespace {

namespace mb = ffmpc::multibody;

// `text` as a TOML basic string.
std::string toml_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\u{:04x}", u);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void run_algorithms(const mb::RobotSetup& robot) {
  const mb::Model& model = *robot.model;
  mb::Data data(model);
  const auto nv = model.nv;
  const Eigen::VectorXd v = Eigen::VectorXd::Constant(nv, 0.1);
  const Eigen::VectorXd tau = Eigen::VectorXd::Zero(nv);
  mb::forward_kinematics(model, data, robot.q0, v, tau);
  mb::update_frame_placements(model, data);
  mb::compute_joint_jacobians(model, data, robot.q0);
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(6, nv);
  mb::frame_jacobian(model, data, robot.contact_frame, mb::ReferenceFrame::local_world_aligned,
                     jacobian);
  (void)mb::rnea(model, data, robot.q0, v, tau);
  (void)mb::crba(model, data, robot.q0);
  (void)mb::aba(model, data, robot.q0, v, tau);
  mb::compute_rnea_derivatives(model, data, robot.q0, v, tau);
  mb::compute_aba_derivatives(model, data, robot.q0, v, tau);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path =
      std::filesystem::path(FFMPC_FUZZ_URDF).lexically_normal();  // exists: read_robot checks
  auto model = mb::parse_urdf(text, path.string());
  if (!model) {
    ffmpc::fuzz::refused(model.error().to_string());
    return 0;
  }
  std::string robot = fmt::format("urdf = {}\n", toml_string(path.string()));
  if (!model->frames.empty()) {
    robot += fmt::format("contact_frame = {}\n", toml_string(model->frames.back().name));
  }
  std::size_t nq = model->nq;
  if (model->nv > 0) {
    robot += fmt::format("lock = {{ {} = 0.0 }}\n", toml_string(model->joints[1].name));
    --nq;
  }
  robot += "q0 = [";
  for (std::size_t i = 0; i < nq; ++i) robot += i == 0 ? "0.0" : ", 0.0";
  robot += "]\n";
  auto config = ffmpc::Config::parse(robot, "fuzz_robot.toml");
  if (!config) return 0;  // a name TOML cannot hold (not UTF-8): nothing of the URDF's to test
  const mb::FileTexts texts{{path, text}};
  auto setup = mb::read_robot(config->root(), &texts);
  if (!setup) {
    ffmpc::fuzz::refused(setup.error().to_string());
    return 0;
  }
  run_algorithms(*setup);
  return 0;
}
