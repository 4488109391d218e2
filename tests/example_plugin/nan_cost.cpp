// A cost term for the tests of failed solves (built for the tests only, never installed): type
// "nan_after", residual 0 with a zero derivative, until its calc calls, counted over the term and
// all its copies (one per node), reach `nan_from_call` (K, >= 1); from that call on the residual
// and its derivative are NaN, for `nan_calls` calls (0, the default: for ever).
//   [[cost]]
//   type = "nan_after"
//   name = "nan"
//   nan_from_call = 5000
//   nan_calls = 2
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>

#include "ffmpc/ocp/cost.hpp"
#include "ffmpc/plugin/abi.hpp"

namespace {

using ffmpc::ocp::CostData;

struct NanData final : CostData {
  using CostData::CostData;
  bool nan = false;  // the last calc gave NaN: calc_diff does too
};

class NanCost final : public ffmpc::ocp::Cost {
 public:
  NanCost(long long from, long long calls) : Cost(1, 0), from_(from), calls_(calls) {}

  [[nodiscard]] ffmpc::Status check(const ffmpc::ocp::SignalLayout& /*layout*/) const override {
    return {};
  }
  [[nodiscard]] std::unique_ptr<CostData> make_data(
      const ffmpc::ocp::SignalLayout& layout) const override {
    return std::make_unique<NanData>(*this, layout);
  }
  void calc(CostData& data, const ffmpc::ocp::Signals& /*signals*/) const override {
    const long long k = ++*count_;
    const bool nan = k >= from_ && (calls_ == 0 || k < from_ + calls_);
    static_cast<NanData&>(data).nan = nan;
    data.r[0] = nan ? std::numeric_limits<double>::quiet_NaN() : 0.0;
  }
  void calc_diff(CostData& data, const ffmpc::ocp::Signals& /*signals*/) const override {
    data.R.setZero();
    data.col_begin = 0;
    data.col_end = static_cast<NanData&>(data).nan ? 1 : 0;
    if (data.col_end == 1) data.R(0, 0) = std::numeric_limits<double>::quiet_NaN();
  }
  [[nodiscard]] std::unique_ptr<Cost> clone() const override {
    return std::make_unique<NanCost>(*this);
  }

 private:
  long long from_;
  long long calls_;
  // Shared by the copies: the count is over every node's term.
  std::shared_ptr<std::atomic<long long>> count_ = std::make_shared<std::atomic<long long>>(0);
};

void register_factories(ffmpc::plugin::Registry& registry) {
  registry.add<ffmpc::ocp::Cost>(
      "nan_after",
      [](const ffmpc::ConfigView& view, const ffmpc::ocp::CostContext& /*context*/)
          -> ffmpc::Result<std::unique_ptr<ffmpc::ocp::Cost>> {
        auto from = view.get_int("nan_from_call", ffmpc::at_least(1));
        if (!from) return std::unexpected(from.error());
        auto calls = view.get_int("nan_calls", 0, ffmpc::non_negative());
        if (!calls) return std::unexpected(calls.error());
        return std::make_unique<NanCost>(*from, *calls);
      });
}

}  // namespace

FFMPC_PLUGIN("1.0.0", register_factories)
