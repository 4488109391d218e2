#include "ffmpc/multibody/robot_setup.hpp"

#include <optional>
#include <string>
#include <vector>

#include "ffmpc/multibody/urdf.hpp"

namespace ffmpc::multibody {
namespace {

Result<Eigen::VectorXd> read_vector(const ConfigView& view, std::string_view key, int size,
                                    std::optional<Eigen::VectorXd> fallback) {
  if (!view.has(key) && fallback) return *fallback;
  auto values = view.get_doubles(key);
  if (!values) return std::unexpected(values.error());
  if (std::ssize(*values) != size) {
    return std::unexpected(
        view.error(key, "needs " + std::to_string(size) +
                            " values (one per joint of the reduced model), got " +
                            std::to_string(values->size())));
  }
  return Eigen::Map<const Eigen::VectorXd>(values->data(), std::ssize(*values));
}

}  // namespace

Result<Eigen::VectorXd> read_torque_limit(const ConfigView& view, const Model& model) {
  const std::vector<double> effort(model.effort_limit.data(),
                                   model.effort_limit.data() + model.effort_limit.size());
  auto limit = view.get_doubles("torque_limit", effort, positive());
  if (!limit) return std::unexpected(limit.error());
  if (std::ssize(*limit) != model.nv) {
    return std::unexpected(view.error("torque_limit", "needs " + std::to_string(model.nv) +
                                                          " values (one per joint), got " +
                                                          std::to_string(limit->size())));
  }
  return Eigen::Map<const Eigen::VectorXd>(limit->data(), std::ssize(*limit));
}

Result<RobotSetup> read_robot(const ConfigView& robot, const FileTexts* texts) {
  auto urdf = robot.get_existing_path("urdf");
  if (!urdf) return std::unexpected(urdf.error());
  LockedJoints locked;
  auto lock = robot.optional_table("lock");
  if (!lock) return std::unexpected(lock.error());
  if (lock->has_value()) {
    for (const std::string& joint : (*lock)->keys()) {
      auto value = (*lock)->get_double(joint);
      if (!value) return std::unexpected(value.error());
      locked.emplace(joint, *value);
    }
  }
  // The snapshot's text of this URDF, if the caller has one; else the file is read.
  const std::string* text = nullptr;
  if (texts != nullptr) {
    const auto found = texts->find(std::filesystem::absolute(*urdf).lexically_normal());
    if (found != texts->end()) text = &found->second;
  }
  auto model = text != nullptr ? parse_urdf(*text, urdf->string(), locked)
                               : load_urdf(urdf->string(), locked);
  if (!model) return std::unexpected(robot.locate(std::move(model.error()), "urdf"));
  RobotSetup setup;
  setup.model = std::make_shared<const Model>(std::move(*model));
  auto frame_name = robot.get_string("contact_frame", "contact");
  if (!frame_name) return std::unexpected(frame_name.error());
  auto frame = setup.model->frame_id(*frame_name);
  if (!frame) return std::unexpected(robot.locate(std::move(frame.error()), "contact_frame"));
  setup.contact_frame = *frame;
  const int nv = setup.model->nv;
  auto q0 = read_vector(robot, "q0", setup.model->nq, std::nullopt);
  if (!q0) return std::unexpected(q0.error());
  auto v0 = read_vector(robot, "v0", nv, Eigen::VectorXd::Zero(nv));
  if (!v0) return std::unexpected(v0.error());
  setup.q0 = std::move(*q0);
  setup.v0 = std::move(*v0);
  return setup;
}

}  // namespace ffmpc::multibody
