#pragma once
// A pure delay of a fixed number of samples on a vector signal, preallocated.

#include <Eigen/Core>
#include <cassert>
#include <vector>

namespace ffmpc::plant {

class DelayLine {
 public:
  DelayLine(int delay, int size)
      : buffer_(static_cast<std::size_t>(delay) + 1, Eigen::VectorXd::Zero(size)) {
    assert(delay >= 0 && size >= 0);
  }

  [[nodiscard]] int delay() const { return static_cast<int>(buffer_.size()) - 1; }

  // Every slot holds `x`: the signal had this value forever before the first push.
  void fill(const Eigen::Ref<const Eigen::VectorXd>& x) {
    for (auto& slot : buffer_) slot = x;
  }
  // Stores `x` and returns the sample pushed delay() pushes ago (x itself when delay() == 0).
  const Eigen::VectorXd& push(const Eigen::Ref<const Eigen::VectorXd>& x) {
    assert(x.size() == buffer_.front().size());
    buffer_[head_] = x;
    head_ = (head_ + 1) % buffer_.size();
    return buffer_[head_];
  }

 private:
  std::vector<Eigen::VectorXd> buffer_;
  std::size_t head_ = 0;
};

}  // namespace ffmpc::plant
