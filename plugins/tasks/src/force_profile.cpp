#include "force_profile.hpp"

#include <array>
#include <string>
#include <vector>

#include "tracking.hpp"

namespace ffmpc::tasks {
namespace {

constexpr std::array<std::string_view, 2> kInterpolations = {"step", "linear"};

}  // namespace

Result<std::unique_ptr<mpc::Task>> make_force_profile(const ConfigView& task,
                                                      const mpc::TaskContext& context) {
  auto position = task.get_doubles("position");
  if (!position) return std::unexpected(position.error());
  if (position->size() != 3) return std::unexpected(task.error("position", "needs 3 values"));
  auto rotation = read_rpy(task, "rotation_rpy");
  if (!rotation) return std::unexpected(rotation.error());
  auto times = task.get_doubles("times");
  if (!times) return std::unexpected(times.error());
  auto forces = task.get_doubles("forces");
  if (!forces) return std::unexpected(forces.error());
  auto interpolation = task.get_choice("interpolation", kInterpolations, "step");
  if (!interpolation) return std::unexpected(interpolation.error());
  if (times->empty()) return std::unexpected(task.error("times", "needs at least one time"));
  if (forces->size() != times->size()) {
    return std::unexpected(task.error("forces", "needs one force per time (" +
                                                    std::to_string(times->size()) + "), got " +
                                                    std::to_string(forces->size())));
  }
  for (std::size_t i = 1; i < times->size(); ++i) {
    if (!((*times)[i] > (*times)[i - 1])) {
      return std::unexpected(task.error("times", "must increase strictly (time " +
                                                     std::to_string(i + 1) + " is not after time " +
                                                     std::to_string(i) + ")"));
    }
  }
  Profiles p;
  p.position = Profile<Eigen::Vector3d>(
      {0.0}, {Eigen::Vector3d((*position)[0], (*position)[1], (*position)[2])},
      Interpolation::step);
  p.held_rotation = *rotation;
  p.force =
      Profile<double>(std::move(*times), std::move(*forces),
                      *interpolation == "linear" ? Interpolation::linear : Interpolation::step);
  return make_tracking_task(task, context, std::move(p));
}

}  // namespace ffmpc::tasks
