#include "ffmpc/multibody/jacobian.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "scalar3.hpp"

namespace ffmpc::multibody {

void compute_joint_jacobians(const Model& model, Data& data, const ConstVectorRef& q) {
  assert(q.size() == model.nq);
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    data.J.col(static_cast<Eigen::Index>(i - 1)) = detail::world_motion_subspace(model, data, i);
  }
}

void compute_joint_jacobians_time_variation(const Model& model, Data& data, const ConstVectorRef& q,
                                            const ConstVectorRef& v) {
  assert(q.size() == model.nq);
  assert(v.size() == model.nv);
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    detail::joint_placement(model, data, i, q[i - 1]);
    const Motion s = detail::world_motion_subspace(model, data, i);
    const auto c = static_cast<Eigen::Index>(i - 1);
    data.J.col(c) = s;
    data.ov[i] = data.ov[model.joints[i].parent.value] + s * v[i - 1];
    data.dJ.col(c) = cross_motion(data.ov[i], s);  // d/dt S_i = v_i × S_i in the world frame
  }
}

// The columns in scalar 3-vectors (scalar3.hpp).
void frame_jacobian(const Model& model, const Data& data, FrameId frame, ReferenceFrame rf,
                    MatrixRef J) {
  assert(J.rows() == 6 && J.cols() == model.nv);
  using namespace detail;
  const Frame& f = model.frames[frame.value];
  const SE3 oMf = data.oMi[f.parent.value] * f.placement;
  const S3 p = load3(oMf.translation);
  if (model.is_chain) {
    const auto nb = static_cast<Eigen::Index>(f.parent.value);
    J.rightCols(J.cols() - nb).setZero();  // the columns past the frame's body
  } else {
    J.setZero();
  }
  for (std::size_t k = f.parent.value; k > 0; k = model.joints[k].parent.value) {
    const auto c = static_cast<Eigen::Index>(k - 1);
    const S6 s = load6(data.J.col(c).data());
    double* o = J.data() + c * J.outerStride();
    if (rf == ReferenceFrame::world) {
      store6(o, s);
      continue;
    }
    const S3 lin = s.l + cross(s.w, p);
    if (rf == ReferenceFrame::local_world_aligned) {
      store3(o, lin);
      store3(o + 3, s.w);
    } else {
      store3(o, mul_transpose(oMf.rotation, lin));
      store3(o + 3, mul_transpose(oMf.rotation, s.w));
    }
  }
}

void frame_jacobian_time_variation(const Model& model, const Data& data, FrameId frame,
                                   ReferenceFrame rf, MatrixRef dJ) {
  assert(dJ.rows() == 6 && dJ.cols() == model.nv);
  const Frame& f = model.frames[frame.value];
  const SE3 oMf = data.oMi[f.parent.value] * f.placement;
  const Vector3& p = oMf.translation;
  const Motion& vw = data.ov[f.parent.value];
  const Vector3 w = vw.tail<3>();
  const Vector3 pdot = vw.head<3>() + w.cross(p);
  dJ.setZero();
  for (std::size_t k = f.parent.value; k > 0; k = model.joints[k].parent.value) {
    const auto c = static_cast<Eigen::Index>(k - 1);
    const Motion s = data.J.col(c);
    const Motion ds = data.dJ.col(c);
    if (rf == ReferenceFrame::world) {
      dJ.col(c).head<6>() = ds;
      continue;
    }
    // LWA column [s + w_s × p; w_s], differentiated in time.
    const Vector3 dlin = ds.head<3>() + ds.tail<3>().cross(p) + s.tail<3>().cross(pdot);
    if (rf == ReferenceFrame::local_world_aligned) {
      dJ.col(c).head<3>() = dlin;
      dJ.col(c).tail<3>() = ds.tail<3>();
    } else {
      // d/dt (Rᵀ x) = Rᵀ (ẋ - ω × x).
      const Vector3 lin = s.head<3>() + s.tail<3>().cross(p);
      dJ.col(c).head<3>().noalias() = oMf.rotation.transpose() * (dlin - w.cross(lin));
      dJ.col(c).tail<3>().noalias() =
          oMf.rotation.transpose() * (ds.tail<3>() - w.cross(s.tail<3>()));
    }
  }
}

}  // namespace ffmpc::multibody
