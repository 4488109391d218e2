#pragma once
// plans.bin, the prediction of every solve of a run ([log] plans = true; docs/run_files.md): one
// JSON header line (format, version, nodes, nq, record_doubles, record, units, formulation,
// contact_frame), then per solve one record of R little-endian float64,
//   t, then for k = 0..N: time_k, p_{x,y,z}_k, lambda_{x,y,z}_k, q_0_k .. q_{nq-1}_k
// with the node values of mpc::PlanPrediction, R = 1 + (N + 1)(7 + nq). Streamed as log.csv is.
#include <filesystem>
#include <string>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/core/json.hpp"
#include "ffmpc/experiment/stream_file.hpp"
#include "ffmpc/mpc/controller.hpp"
#include "ffmpc/mpc/plan_prediction.hpp"

namespace ffmpc::experiment {

inline constexpr int kPlansVersion = 1;

// The header of plans.bin for plans of `controller` (its formulation, horizon and contact frame).
[[nodiscard]] Json plans_header(const mpc::Controller& controller);

class PlansFile {
 public:
  // Creates `path` with the header of `controller`'s plans (which must outlive the file).
  [[nodiscard]] static Result<PlansFile> create(const std::filesystem::path& path,
                                                const mpc::Controller& controller);

  // Appends the record of the controller's plan in force (Controller::commanded_plan()) with the
  // contact modes it was solved with. No allocation.
  void write(const mpc::Controller& controller);

  [[nodiscard]] StreamFile& file() { return file_; }
  [[nodiscard]] const StreamFile& file() const { return file_; }

 private:
  PlansFile(StreamFile file, const mpc::Controller& controller);
  StreamFile file_;
  mpc::PlanPrediction prediction_;
  std::vector<double> record_;
};

}  // namespace ffmpc::experiment
