#include "ffmpc/ocp/signals.hpp"

#include "ffmpc/multibody/jacobian.hpp"

namespace ffmpc::ocp {

bool disjoint_selections(const SignalLayout& layout, std::initializer_list<Signal> signals) {
  for (auto a = signals.begin(); a != signals.end(); ++a) {
    const SignalShape& sa = layout[*a];
    if (sa.structure != SignalStructure::selection) return false;
    for (auto b = signals.begin(); b != a; ++b) {
      const SignalShape& sb = layout[*b];
      if (sa.offset < sb.offset + sb.dim && sb.offset < sa.offset + sa.dim) return false;
    }
  }
  return true;
}

Signals::Signals(const SignalLayout& layout) : layout_(layout) {
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    const SignalShape& shape = layout.shapes[i];
    assert(shape.dim >= 0);
    assert(shape.col_begin >= 0 && shape.col_begin <= shape.col_end &&
           shape.col_end <= layout.nz());
    values_[i] = Eigen::VectorXd::Zero(shape.dim);
    if (shape.structure == SignalStructure::dense) {
      jacobians_[i] = Eigen::MatrixXd::Zero(shape.dim, layout.nz());
    }
  }
  const int nv = layout[Signal::q].dim;  // the q signal is the robot's configuration (nq = nv)
  frame_J_ = multibody::Matrix6X::Zero(6, nv);
  frame_q_ = Eigen::VectorXd::Zero(nv);
}

const multibody::Matrix6X& Signals::frame_jacobian_lwa(multibody::FrameId frame) const {
  assert(model != nullptr && kinematics != nullptr && has(Signal::q));
  const Eigen::VectorXd& q = value(Signal::q);
  if (!frame_valid_ || frame_id_ != frame || frame_q_ != q) {
    multibody::frame_jacobian(*model, *kinematics, frame,
                              multibody::ReferenceFrame::local_world_aligned, frame_J_);
    frame_q_ = q;
    frame_id_ = frame;
    frame_valid_ = true;
  }
  return frame_J_;
}

void Signals::chain(Signal s, const Eigen::Ref<const Eigen::MatrixXd>& dr_ds,
                    Eigen::Ref<Eigen::MatrixXd> dr_dz) const {
  const SignalShape& shape = layout_[s];
  assert(dr_ds.cols() == shape.dim && dr_dz.cols() == layout_.nz() && dr_ds.rows() == dr_dz.rows());
  switch (shape.structure) {
    case SignalStructure::absent: assert(false && "chain on an absent signal"); break;
    case SignalStructure::selection: dr_dz.middleCols(shape.offset, shape.dim) += dr_ds; break;
    case SignalStructure::dense: {
      const int n = shape.col_end - shape.col_begin;
      dr_dz.middleCols(shape.col_begin, n).noalias() +=
          dr_ds * jacobians_[index(s)].middleCols(shape.col_begin, n);
      break;
    }
  }
}

void Signals::chain_identity(Signal s, double scale, Eigen::Ref<Eigen::MatrixXd> dr_dz) const {
  const SignalShape& shape = layout_[s];
  assert(dr_dz.rows() == shape.dim && dr_dz.cols() == layout_.nz());
  switch (shape.structure) {
    case SignalStructure::absent: assert(false && "chain on an absent signal"); break;
    case SignalStructure::selection:
      dr_dz.middleCols(shape.offset, shape.dim).diagonal().array() += scale;
      break;
    case SignalStructure::dense: {
      const int n = shape.col_end - shape.col_begin;
      dr_dz.middleCols(shape.col_begin, n) +=
          scale * jacobians_[index(s)].middleCols(shape.col_begin, n);
      break;
    }
  }
}

}  // namespace ffmpc::ocp
