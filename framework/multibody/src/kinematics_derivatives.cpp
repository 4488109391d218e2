#include "ffmpc/multibody/kinematics_derivatives.hpp"

#include <cassert>

#include "joint_ops.hpp"
#include "scalar3.hpp"

namespace ffmpc::multibody {
namespace {

// World-frame derivatives of the twist v_i and spatial acceleration a_i of body i w.r.t. q_k,
// v_k, for k ⪯ i (the subtree of k moves rigidly with S_k):
//   ∂v_i/∂q_k = S_k × (v_i - v_λ(k)),   ∂v_i/∂v_k = S_k,
//   ∂a_i/∂q_k = S_k × (a_i - a_λ(k)) - (S_k × v_λ(k)) × (v_i - v_λ(k)),
//   ∂a_i/∂v_k = S_k × v_i + 2 v_λ(k) × S_k,   ∂a_i/∂a_k = S_k.
struct Columns {
  Motion dv_dq, dv_dv, da_dq, da_dv, da_da;
};

struct FrameState {
  std::size_t body;
  SE3 oMf;
  Motion v, a;  // world twist and spatial acceleration of the body
};

FrameState frame_state(const Model& model, const Data& data, FrameId frame) {
  const Frame& f = model.frames[frame.value];
  return {f.parent.value, data.oMi[f.parent.value] * f.placement, data.ov[f.parent.value],
          data.oa[f.parent.value]};
}

Columns world_columns(const Model& model, const Data& data, const FrameState& st, std::size_t k) {
  const Motion s = data.J.col(static_cast<Eigen::Index>(k - 1));
  const std::size_t p = model.joints[k].parent.value;
  const Motion& vp = data.ov[p];
  const Motion& ap = data.oa[p];
  const Motion dv = st.v - vp;
  Columns c;
  c.dv_dq = cross_motion(s, dv);
  c.dv_dv = s;
  c.da_dq = cross_motion(s, st.a - ap) - cross_motion(cross_motion(s, vp), dv);
  c.da_dv = cross_motion(s, st.v) + 2.0 * cross_motion(vp, s);
  c.da_da = s;
  return c;
}

// Expresses world-frame derivative columns in rf. x is the world quantity (v_i or a_i) whose
// derivative d_q/d_v/... is given; the q-derivative gets the motion of the frame itself.
Motion lwa_q(const Motion& d, const Motion& x, const Motion& s, const Vector3& p) {
  // x_lwa = [x_l + x_ω × p; x_ω]; ∂p/∂q_k = s_l + s_ω × p.
  Motion r;
  r.head<3>() =
      d.head<3>() + d.tail<3>().cross(p) + x.tail<3>().cross(s.head<3>() + s.tail<3>().cross(p));
  r.tail<3>() = d.tail<3>();
  return r;
}

Motion lwa(const Motion& d, const Vector3& p) {
  Motion r;
  r.head<3>() = d.head<3>() + d.tail<3>().cross(p);
  r.tail<3>() = d.tail<3>();
  return r;
}

void put(MatrixRef out, Eigen::Index col, ReferenceFrame rf, const SE3& oMf, const Motion& d_world,
         const Motion& d_lwa, const Motion& d_local_world) {
  switch (rf) {
    case ReferenceFrame::world: out.col(col).head<6>() = d_world; break;
    case ReferenceFrame::local_world_aligned: out.col(col).head<6>() = d_lwa; break;
    case ReferenceFrame::local: out.col(col).head<6>() = oMf.act_inv_motion(d_local_world); break;
  }
}

// Zeroes the columns of out that the sweep over the frame's ancestors does not write: all of them
// in a tree, the ones past the frame's body in a chain.
void zero_unwritten(const Model& model, std::size_t body, MatrixRef out) {
  if (!model.is_chain) {
    out.setZero();
  } else {
    const auto nb = static_cast<Eigen::Index>(body);
    out.rightCols(out.cols() - nb).setZero();
  }
}

}  // namespace

void compute_kinematics_derivatives(const Model& model, Data& data, const ConstVectorRef& q,
                                    const ConstVectorRef& v, const ConstVectorRef& a) {
  forward_kinematics(model, data, q, v, a);
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    data.J.col(static_cast<Eigen::Index>(i - 1)) = detail::world_motion_subspace(model, data, i);
  }
}

// The world and LOCAL_WORLD_ALIGNED columns in scalar 3-vectors (scalar3.hpp: Eigen's small
// temporaries stalled on store forwarding here); LOCAL keeps the 6-vector form.
void frame_velocity_derivatives(const Model& model, const Data& data, FrameId frame,
                                ReferenceFrame rf, MatrixRef dv_dq, MatrixRef dv_dv) {
  assert(dv_dq.rows() == 6 && dv_dq.cols() == model.nv);
  assert(dv_dv.rows() == 6 && dv_dv.cols() == model.nv);
  const FrameState st = frame_state(model, data, frame);
  if (rf == ReferenceFrame::local) {
    dv_dq.setZero();
    dv_dv.setZero();
    for (std::size_t k = st.body; k > 0; k = model.joints[k].parent.value) {
      const auto ck = static_cast<Eigen::Index>(k - 1);
      const Motion s = data.J.col(ck);
      const Motion dvq = cross_motion(s, st.v - data.ov[model.joints[k].parent.value]);
      // LOCAL: X⁻¹ (∂v - S_k × v) since the frame itself moves with S_k.
      dv_dq.col(ck).head<6>() = st.oMf.act_inv_motion(dvq - cross_motion(s, st.v));
      dv_dv.col(ck).head<6>() = st.oMf.act_inv_motion(s);
    }
    return;
  }
  zero_unwritten(model, st.body, dv_dq);
  zero_unwritten(model, st.body, dv_dv);
  using namespace detail;
  const bool lwa_frame = rf == ReferenceFrame::local_world_aligned;
  const S3 p = load3(st.oMf.translation);
  const S6 v = load6(st.v.data());
  for (std::size_t k = st.body; k > 0; k = model.joints[k].parent.value) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    // ∂v_i/∂q_k = S_k × (v_i - v_λ(k)), ∂v_i/∂v_k = S_k (world).
    const S6 s = load6(data.J.col(ck).data());
    const S6 dvq = cross_m(s, v - load6(data.ov[model.joints[k].parent.value].data()));
    double* oq = dv_dq.data() + ck * dv_dq.outerStride();
    double* ov = dv_dv.data() + ck * dv_dv.outerStride();
    if (lwa_frame) {
      // x_lwa = [x_l + x_ω × p; x_ω]; ∂p/∂q_k = s_l + s_ω × p.
      const S3 jl = s.l + cross(s.w, p);
      store3(oq, dvq.l + cross(dvq.w, p) + cross(v.w, jl));
      store3(oq + 3, dvq.w);
      store3(ov, jl);
      store3(ov + 3, s.w);
    } else {
      store6(oq, dvq);
      store6(ov, s);
    }
  }
}

void frame_acceleration_derivatives(const Model& model, const Data& data, FrameId frame,
                                    ReferenceFrame rf, MatrixRef dv_dq, MatrixRef dv_dv,
                                    MatrixRef da_dq, MatrixRef da_dv, MatrixRef da_da) {
  frame_velocity_derivatives(model, data, frame, rf, dv_dq, dv_dv);
  assert(da_dq.rows() == 6 && da_dq.cols() == model.nv);
  assert(da_dv.rows() == 6 && da_dv.cols() == model.nv);
  assert(da_da.rows() == 6 && da_da.cols() == model.nv);
  const FrameState st = frame_state(model, data, frame);
  const Vector3& p = st.oMf.translation;
  da_dq.setZero();
  da_dv.setZero();
  da_da.setZero();
  for (std::size_t k = st.body; k > 0; k = model.joints[k].parent.value) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    const Columns c = world_columns(model, data, st, k);
    const Motion s = c.da_da;
    put(da_dq, ck, rf, st.oMf, c.da_dq, lwa_q(c.da_dq, st.a, s, p),
        c.da_dq - cross_motion(s, st.a));
    put(da_dv, ck, rf, st.oMf, c.da_dv, lwa(c.da_dv, p), c.da_dv);
    put(da_da, ck, rf, st.oMf, c.da_da, lwa(c.da_da, p), c.da_da);
  }
}

void frame_classical_acceleration_derivatives(const Model& model, const Data& data, FrameId frame,
                                              ReferenceFrame rf, MatrixRef dacc_dq,
                                              MatrixRef dacc_dv, MatrixRef dacc_da) {
  assert(dacc_dq.rows() == 3 && dacc_dq.cols() == model.nv);
  assert(dacc_dv.rows() == 3 && dacc_dv.cols() == model.nv);
  assert(dacc_da.rows() == 3 && dacc_da.cols() == model.nv);
  const FrameState st = frame_state(model, data, frame);
  const Vector3& p = st.oMf.translation;
  const Matrix3& R = st.oMf.rotation;
  // World-aligned classical acceleration p̈ = a_l + ω × v_l (LWA components).
  const Vector3 w = st.v.tail<3>();
  const Vector3 vl = st.v.head<3>() + w.cross(p);
  const Vector3 al = st.a.head<3>() + st.a.tail<3>().cross(p);
  const Vector3 acc = al + w.cross(vl);
  dacc_dq.setZero();
  dacc_dv.setZero();
  dacc_da.setZero();
  for (std::size_t k = st.body; k > 0; k = model.joints[k].parent.value) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    const Columns c = world_columns(model, data, st, k);
    const Motion s = c.da_da;
    const Motion dvq = lwa_q(c.dv_dq, st.v, s, p);
    const Motion daq = lwa_q(c.da_dq, st.a, s, p);
    const Motion dvv = lwa(c.dv_dv, p);
    const Motion dav = lwa(c.da_dv, p);
    Vector3 dq = daq.head<3>() + dvq.tail<3>().cross(vl) + w.cross(dvq.head<3>());
    Vector3 dv = dav.head<3>() + dvv.tail<3>().cross(vl) + w.cross(dvv.head<3>());
    Vector3 da = lwa(c.da_da, p).head<3>();
    if (rf == ReferenceFrame::local) {
      // acc_local = Rᵀ acc_lwa and ∂R/∂q_k = [s_ω]× R.
      dq = R.transpose() * (dq - s.tail<3>().cross(acc));
      dv = R.transpose() * dv;
      da = R.transpose() * da;
    }
    dacc_dq.col(ck).head<3>() = dq;
    dacc_dv.col(ck).head<3>() = dv;
    dacc_da.col(ck).head<3>() = da;
  }
}

// The columns of world_columns / lwa_q / lwa for the contact point, term by term, in scalar
// 3-vectors (scalar3.hpp).
void frame_point_derivatives(const Model& model, const Data& data, FrameId frame, MatrixRef dvel_dq,
                             MatrixRef dacc_dq, MatrixRef dacc_dv) {
  assert(dvel_dq.rows() == 3 && dvel_dq.cols() == model.nv);
  assert(dacc_dq.rows() == 3 && dacc_dq.cols() == model.nv);
  assert(dacc_dv.rows() == 3 && dacc_dv.cols() == model.nv);
  using namespace detail;
  const FrameState st = frame_state(model, data, frame);
  const S3 p = load3(st.oMf.translation);
  const S6 v = load6(st.v.data());
  const S6 a = load6(st.a.data());
  const S3 vl = v.l + cross(v.w, p);  // ṗ
  zero_unwritten(model, st.body, dvel_dq);
  zero_unwritten(model, st.body, dacc_dq);
  zero_unwritten(model, st.body, dacc_dv);
  for (std::size_t k = st.body; k > 0; k = model.joints[k].parent.value) {
    const auto ck = static_cast<Eigen::Index>(k - 1);
    const std::size_t pk = model.joints[k].parent.value;
    const S6 s = load6(data.J.col(ck).data());
    const S6 vp = load6(data.ov[pk].data());
    const S6 ap = load6(data.oa[pk].data());
    const S6 dv = v - vp;
    // World columns: ∂v/∂q_k, ∂a/∂q_k, ∂a/∂v_k (world_columns).
    const S6 dv_dq = cross_m(s, dv);
    const S6 da_dq = cross_m(s, a - ap) - cross_m(cross_m(s, vp), dv);
    const S6 da_dv = cross_m(s, v) + 2.0 * cross_m(vp, s);
    // In LOCAL_WORLD_ALIGNED (lwa_q, lwa), jl = ∂p/∂q_k.
    const S3 jl = s.l + cross(s.w, p);
    const S3 dvq_l = dv_dq.l + cross(dv_dq.w, p) + cross(v.w, jl);
    const S3 daq_l = da_dq.l + cross(da_dq.w, p) + cross(a.w, jl);
    const S3 dav_l = da_dv.l + cross(da_dv.w, p);
    // p̈ = a_l + ω × ṗ (LWA): its q- and v-columns.
    store3(dvel_dq.data() + ck * dvel_dq.outerStride(), dvq_l);
    store3(dacc_dq.data() + ck * dacc_dq.outerStride(),
           daq_l + cross(dv_dq.w, vl) + cross(v.w, dvq_l));
    store3(dacc_dv.data() + ck * dacc_dv.outerStride(), dav_l + cross(s.w, vl) + cross(v.w, jl));
  }
}

}  // namespace ffmpc::multibody
