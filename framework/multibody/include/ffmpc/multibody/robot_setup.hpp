#pragma once
// The robot of a config's [robot] table, as both sides of an experiment build it: the controller
// models it, the plant simulates (or drives) the same robot.
//   [robot]  urdf, contact_frame = "contact", lock = { joint = value }, q0, v0 (default 0)
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/multibody/model.hpp"

namespace ffmpc::multibody {

struct RobotSetup {
  std::shared_ptr<const Model> model;
  FrameId contact_frame{};
  Eigen::VectorXd q0, v0;
};

// Texts to read instead of the files they name, by absolute path (a study's snapshot of its
// URDFs: a file edited while the study runs changes no run).
using FileTexts = std::map<std::filesystem::path, std::string>;

// The URDF is read from `texts` when it holds robot.urdf's path, else from the file.
// The declaration of [robot]'s keys.
[[nodiscard]] KeyList robot_keys();
[[nodiscard]] Result<RobotSetup> read_robot(const ConfigView& robot,
                                            const FileTexts* texts = nullptr);

// `torque_limit` of `view` (N m, positive, one per joint of the reduced model), by default the
// URDF's effort limits: the key the plant's safety layer and the MPC's constraints share.
struct TorqueLimitKeys {
  std::optional<Eigen::VectorXd> torque_limit;
  static void declare(Declaration<TorqueLimitKeys>& d);
};
[[nodiscard]] Result<Eigen::VectorXd> read_torque_limit(const ConfigView& view, const Model& model);

}  // namespace ffmpc::multibody
