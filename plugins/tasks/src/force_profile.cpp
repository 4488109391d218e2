#include "force_profile.hpp"

#include <string>
#include <vector>

#include "tracking.hpp"

namespace ffmpc::tasks {
namespace {

struct ForceProfileKeys {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d rotation_rpy = tool_down_rpy;
  std::vector<double> times, forces;
  std::string interpolation = "step";
  static void declare(Declaration<ForceProfileKeys>& d) {
    d.key("position", &ForceProfileKeys::position)
        .required()
        .unit("m")
        .doc("the end-effector position held, world axes");
    d.key("rotation_rpy", &ForceProfileKeys::rotation_rpy)
        .unit("rad")
        .doc("the tool orientation held (roll, pitch, yaw); default: pointing down");
    d.key("times", &ForceProfileKeys::times)
        .required()
        .unit("s")
        .doc("the times of the force samples, strictly increasing");
    d.key("forces", &ForceProfileKeys::forces)
        .required()
        .unit("N")
        .doc("one normal force per time: the first before it, the last after; > 0: in contact");
    d.key("interpolation", &ForceProfileKeys::interpolation)
        .choices({"step", "linear"})
        .doc("between samples: hold (a square signal) or linear");
    d.check([](const ConfigView& task, ForceProfileKeys& k) -> Status {
      if (k.times.empty()) return std::unexpected(task.error("times", "needs at least one time"));
      if (k.forces.size() != k.times.size()) {
        return std::unexpected(task.error("forces", "needs one force per time (" +
                                                        std::to_string(k.times.size()) + "), got " +
                                                        std::to_string(k.forces.size())));
      }
      for (std::size_t i = 1; i < k.times.size(); ++i) {
        if (!(k.times[i] > k.times[i - 1])) {
          return std::unexpected(
              task.error("times", "must increase strictly (time " + std::to_string(i + 1) +
                                      " is not after time " + std::to_string(i) + ")"));
        }
      }
      return {};
    });
  }
};

}  // namespace

Result<std::unique_ptr<mpc::Task>> make_force_profile(const ConfigView& task,
                                                      const mpc::TaskContext& context) {
  ForceProfileKeys k = FFMPC_TRY(parse<ForceProfileKeys>(task));
  Profiles p;
  p.position = Profile<Eigen::Vector3d>({0.0}, {k.position}, Interpolation::step);
  p.held_rotation = rpy_quaternion(k.rotation_rpy);
  p.force =
      Profile<double>(std::move(k.times), std::move(k.forces),
                      k.interpolation == "linear" ? Interpolation::linear : Interpolation::step);
  return make_tracking_task(task, context, std::move(p));
}

KeyList force_profile_keys() {
  KeyList out = keys<ForceProfileKeys>();
  for (KeyInfo& k : tracking_keys()) out.push_back(std::move(k));
  return out;
}

}  // namespace ffmpc::tasks
