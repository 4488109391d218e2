#include "ffmpc/plant/plant.hpp"

namespace ffmpc::plant {

Status Plant::check_external_wrench(multibody::FrameId /*frame*/) const {
  return fail(ErrorKind::config, "this plant takes no external wrench (no [[plant.disturbance]])");
}

void Plant::apply_external_wrench(multibody::FrameId /*frame*/, const Eigen::Vector3d& /*force*/,
                                  const Eigen::Vector3d& /*torque*/) {}

}  // namespace ffmpc::plant
