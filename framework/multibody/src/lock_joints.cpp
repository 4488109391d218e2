#include "ffmpc/multibody/lock_joints.hpp"

#include <cmath>

namespace ffmpc::multibody {

Result<Model> lock_joints(const Model& model, const LockedJoints& locked) {
  const std::size_t n = model.njoints();
  std::vector<bool> is_locked(n, false);
  std::vector<double> value(n, 0.0);
  for (const auto& [name, q] : locked) {
    Result<JointId> id = model.joint_id(name);
    if (!id) return std::unexpected(std::move(id.error()).note("while locking joints"));
    if (!std::isfinite(q)) {
      return fail(ErrorKind::invalid_argument,
                  "locked value of joint '" + name + "' is not finite");
    }
    is_locked[id->value] = true;
    value[id->value] = q;
  }

  Model r;
  r.name = model.name;
  r.gravity = model.gravity;
  r.joints.push_back(model.joints[0]);
  r.inertias.push_back(Inertia::zero());
  // Old joint -> new joint carrying its body, and the old joint frame in the new one.
  std::vector<JointId> target(n, universe);
  std::vector<SE3> offset(n, SE3::identity());
  std::vector<Eigen::Index> kept;
  for (std::size_t i = 1; i < n; ++i) {
    const Joint& j = model.joints[i];
    const std::size_t p = j.parent.value;
    if (is_locked[i]) {
      target[i] = target[p];
      offset[i] = offset[p] * j.placement * j.joint_transform(value[i]);
    } else {
      Joint nj = j;
      nj.parent = target[p];
      nj.placement = offset[p] * j.placement;
      target[i] = JointId{r.joints.size()};
      r.joints.push_back(nj);
      r.inertias.push_back(Inertia::zero());
      kept.push_back(static_cast<Eigen::Index>(j.idx_v));
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    Inertia& y = r.inertias[target[i].value];
    y = y + model.inertias[i].transformed(offset[i]);
  }
  for (const Frame& f : model.frames) {
    Frame nf = f;
    nf.parent = target[f.parent.value];
    nf.placement = offset[f.parent.value] * f.placement;
    if (f.type == FrameType::joint && is_locked[f.parent.value]) nf.type = FrameType::fixed_joint;
    r.frames.push_back(nf);
  }
  const auto nk = static_cast<Eigen::Index>(kept.size());
  auto select = [&](const Eigen::VectorXd& full) {
    Eigen::VectorXd out(nk);
    for (Eigen::Index k = 0; k < nk; ++k) out[k] = full[kept[static_cast<std::size_t>(k)]];
    return out;
  };
  r.lower_position_limit = select(model.lower_position_limit);
  r.upper_position_limit = select(model.upper_position_limit);
  r.velocity_limit = select(model.velocity_limit);
  r.effort_limit = select(model.effort_limit);
  r.damping = select(model.damping);
  r.friction = select(model.friction);
  r.finalize();
  return r;
}

}  // namespace ffmpc::multibody
