#pragma once
// The kinematic tree of a fixed-base robot with 1-DoF joints (revolute, continuous, prismatic).
// Joint 0 is the universe (the fixed base); joint i > 0 has parent(i) < i and moves the body i.
// Its coordinate is q[i - 1] (nq = nv = number of joints). URDF fixed joints are merged into
// their parent body and their child links are kept as frames.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "ffmpc/core/error.hpp"
#include "ffmpc/multibody/spatial.hpp"

namespace ffmpc::multibody {

// Newtypes so that joint and frame indices cannot be mixed up.
struct JointId {
  std::size_t value = 0;
  friend bool operator==(JointId, JointId) = default;
  friend auto operator<=>(JointId, JointId) = default;
};
struct FrameId {
  std::size_t value = 0;
  friend bool operator==(FrameId, FrameId) = default;
  friend auto operator<=>(FrameId, FrameId) = default;
};

inline constexpr JointId universe{0};

// Where a frame quantity is expressed (Pinocchio's convention):
// local: in the frame itself; world: in the world frame at the world origin;
// local_world_aligned: at the frame's origin with the world's axes.
enum class ReferenceFrame { local, world, local_world_aligned };

enum class JointType { revolute, continuous, prismatic };
// Fast-path classification of the joint axis (computed when the model is built).
enum class AxisKind { x, y, z, general };

struct Joint {
  std::string name;
  JointId parent;
  SE3 placement;  // parentMjoint at q = 0
  JointType type = JointType::revolute;
  Vector3 axis = Vector3::UnitZ();  // unit axis in the joint frame
  AxisKind axis_kind = AxisKind::z;
  std::size_t idx_v = 0;  // index in q and v (= id - 1)
  // Motion subspace in the joint frame: [0; axis] (revolute) or [axis; 0] (prismatic).
  [[nodiscard]] Motion motion_subspace() const;
  // jointMchild: the displacement of the joint at coordinate qi.
  [[nodiscard]] SE3 joint_transform(double qi) const;
};

enum class FrameType { body, joint, fixed_joint, op };

struct Frame {
  std::string name;
  JointId parent;  // the joint whose body carries the frame
  SE3 placement;   // jointMframe
  FrameType type = FrameType::body;
};

struct Model {
  std::string name;
  int nq = 0;
  int nv = 0;
  std::vector<Joint> joints;      // joints[0] is the universe
  std::vector<Inertia> inertias;  // inertias[i]: body of joint i, in joint i's frame
  std::vector<Frame> frames;
  // Per-coordinate limits and URDF dynamics (size nv). Continuous joints have infinite position
  // limits. Damping and friction are kept for the plant, never added to the rigid-body terms.
  Eigen::VectorXd lower_position_limit;
  Eigen::VectorXd upper_position_limit;
  Eigen::VectorXd velocity_limit;
  Eigen::VectorXd effort_limit;
  Eigen::VectorXd damping;
  Eigen::VectorXd friction;
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);
  // subtree_end[i]: one past the last joint of the subtree of i (joints are in depth-first order,
  // so the subtree of i is [i, subtree_end[i])).
  std::vector<std::size_t> subtree_end;
  // Every joint's parent is the previous joint (a serial chain such as the iiwa): the ancestors of
  // joint i are then joints 1..i and the recursions use dense column blocks.
  bool is_chain = true;

  [[nodiscard]] std::size_t njoints() const { return joints.size(); }  // including the universe
  [[nodiscard]] std::size_t nframes() const { return frames.size(); }
  // Names of the moving joints, in coordinate order.
  [[nodiscard]] std::vector<std::string> joint_names() const;
  [[nodiscard]] std::vector<std::string> frame_names() const;
  // A frame by name; the error names the closest frame names.
  [[nodiscard]] Result<FrameId> frame_id(std::string_view name) const;
  [[nodiscard]] Result<JointId> joint_id(std::string_view name) const;
  [[nodiscard]] const Frame& frame(FrameId id) const { return frames[id.value]; }
  [[nodiscard]] const Joint& joint(JointId id) const { return joints[id.value]; }
  [[nodiscard]] double total_mass() const;
  // Recomputes subtree_end and idx_v, checks the tree order. Called by the builders.
  void finalize();
};

}  // namespace ffmpc::multibody
