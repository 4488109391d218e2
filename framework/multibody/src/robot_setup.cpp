#include "ffmpc/multibody/robot_setup.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "ffmpc/multibody/urdf.hpp"

namespace ffmpc::multibody {
namespace {

// [robot]. q0 and v0 have one value per joint of the reduced model (checked once it is built).
struct RobotKeys {
  std::filesystem::path urdf;
  std::map<std::string, double> lock;
  std::string contact_frame = "contact";
  Eigen::VectorXd q0;
  std::optional<Eigen::VectorXd> v0;
  static void declare(Declaration<RobotKeys>& d) {
    d.key("urdf", &RobotKeys::urdf).required().doc("the robot's URDF, beside the config");
    d.key("lock", &RobotKeys::lock)
        .unit("rad or m")
        .doc("joints held at a position, by name: the model is the reduced one");
    d.key("contact_frame", &RobotKeys::contact_frame)
        .doc("the frame in contact (the end effector of the cost terms)");
    d.key("q0", &RobotKeys::q0).required().doc("the initial joint positions (one per joint)");
    d.key("v0", &RobotKeys::v0).doc("the initial joint velocities; default: zero");
  }
};

Status check_size(const ConfigView& view, std::string_view key, const Eigen::VectorXd& v,
                  int size) {
  if (v.size() == size) return {};
  return std::unexpected(view.error(key, "needs " + std::to_string(size) +
                                             " values (one per joint of the reduced model), got " +
                                             std::to_string(v.size())));
}

}  // namespace

KeyList robot_keys() {
  return keys<RobotKeys>();
}

void TorqueLimitKeys::declare(Declaration<TorqueLimitKeys>& d) {
  d.key("torque_limit", &TorqueLimitKeys::torque_limit)
      .bounds(positive())
      .unit("N m")
      .doc("one per joint of the reduced model; default: the URDF's effort limits");
}

Result<Eigen::VectorXd> read_torque_limit(const ConfigView& view, const Model& model) {
  const TorqueLimitKeys keys = FFMPC_TRY(parse<TorqueLimitKeys>(view));
  if (!keys.torque_limit) return model.effort_limit;
  if (keys.torque_limit->size() != model.nv) {
    return std::unexpected(view.error(
        "torque_limit", "needs " + std::to_string(model.nv) + " values (one per joint), got " +
                            std::to_string(keys.torque_limit->size())));
  }
  return *keys.torque_limit;
}

Result<RobotSetup> read_robot(const ConfigView& robot, const FileTexts* texts) {
  const RobotKeys keys = FFMPC_TRY(parse<RobotKeys>(robot));
  const LockedJoints locked(keys.lock.begin(), keys.lock.end());
  // The snapshot's text of this URDF, if the caller has one; else the file is read.
  const std::string* text = nullptr;
  if (texts != nullptr) {
    const auto found = texts->find(std::filesystem::absolute(keys.urdf).lexically_normal());
    if (found != texts->end()) text = &found->second;
  }
  auto model = text != nullptr ? parse_urdf(*text, keys.urdf.string(), locked)
                               : load_urdf(keys.urdf.string(), locked);
  if (!model) return std::unexpected(robot.locate(std::move(model.error()), "urdf"));
  RobotSetup setup;
  setup.model = std::make_shared<const Model>(std::move(*model));
  auto frame = setup.model->frame_id(keys.contact_frame);
  if (!frame) return std::unexpected(robot.locate(std::move(frame.error()), "contact_frame"));
  setup.contact_frame = *frame;
  const int nv = setup.model->nv;
  FFMPC_TRY(check_size(robot, "q0", keys.q0, setup.model->nq));
  setup.q0 = keys.q0;
  setup.v0 = keys.v0.value_or(Eigen::VectorXd::Zero(nv));
  FFMPC_TRY(check_size(robot, "v0", setup.v0, nv));
  return setup;
}

}  // namespace ffmpc::multibody
