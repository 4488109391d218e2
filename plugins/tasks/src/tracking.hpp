#pragma once
// A task that tracks time profiles of the end-effector position, the tool orientation and the
// normal contact force, each evaluated at each node's own time t + k dt. A node is in contact
// when its normal-force reference is positive; the anchor is set to the contact-frame position of
// x0 at the first plan of each contact episode (a plan with a node in contact after one without).
// The force term is on at the nodes in contact only. The force_profile and trajectory_file tasks
// are this task with profiles from their keys or from a file.
#include <initializer_list>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/parameters.hpp"
#include "ffmpc/mpc/task.hpp"

namespace ffmpc::tasks {

enum class Interpolation { step, linear };

// Samples (t_i, y_i), t strictly increasing: y_0 before t_0, the last sample after the last time,
// and in between the sample of the interval's start (step) or the linear interpolation (for
// rotations: the slerp of the quaternions).
template <class T>
class Profile {
 public:
  Profile() = default;
  Profile(std::vector<double> times, std::vector<T> values, Interpolation interpolation)
      : times_(std::move(times)), values_(std::move(values)), interpolation_(interpolation) {}
  [[nodiscard]] bool empty() const { return times_.empty(); }
  [[nodiscard]] T at(double t) const;

 private:
  std::vector<double> times_;
  std::vector<T> values_;
  Interpolation interpolation_ = Interpolation::linear;
};

struct Profiles {
  Profile<Eigen::Vector3d> position;     // world (m)
  Profile<Eigen::Quaterniond> rotation;  // the tool's orientation in the world; empty: hold
  Eigen::Quaterniond held_rotation = Eigen::Quaterniond::Identity();  // when `rotation` is empty
  Profile<double> force;  // normal force (N); empty: never in contact
  // The translation term's axes weights at the nodes in contact (empty: its [[cost]] weights
  // throughout), e.g. [1, 1, 0] to leave the normal direction to the force term.
  Eigen::VectorXd contact_axes_weights;
};

// Reads the keys of TrackingKeys from `task` and makes the task. A cost name left at its default
// that no term has leaves that reference alone; the force term is needed when `profiles.force`
// is not empty.
[[nodiscard]] Result<std::unique_ptr<mpc::Task>> make_tracking_task(const ConfigView& task,
                                                                    const mpc::TaskContext& context,
                                                                    Profiles profiles);
// Their declaration, which the tasks built on it add to their own.
[[nodiscard]] KeyList tracking_keys();

// The keys of [task] that name the [[cost]] terms a task drives.
struct CostNames {
  std::string translation = "translation", rotation = "rotation", force = "force";
  static void declare(Declaration<CostNames>& d);
};
struct CostHandles {
  std::optional<mpc::CostHandle> translation, rotation, force;
};
// The terms `names` names in `task`'s context. A name given in `task` that no term has is an
// error, a default one leaves that handle empty; a term whose reference has the wrong size is an
// error.
[[nodiscard]] Result<CostHandles> find_cost_terms(const ConfigView& task,
                                                  const mpc::TaskContext& context,
                                                  const CostNames& names);

// Roll, pitch, yaw as a rotation R = Rz(yaw) Ry(pitch) Rx(roll); the tasks' default is (pi, 0,
// pi): the tool pointing down.
inline const Eigen::Vector3d tool_down_rpy(std::numbers::pi, 0.0, std::numbers::pi);
[[nodiscard]] Eigen::Quaterniond rpy_quaternion(const Eigen::Vector3d& rpy);

}  // namespace ffmpc::tasks
