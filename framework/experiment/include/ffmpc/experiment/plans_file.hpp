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
#include "ffmpc/mpc/formulation.hpp"
#include "ffmpc/mpc/plan_prediction.hpp"

namespace ffmpc::experiment {

inline constexpr int kPlansVersion = 1;

// The header of plans.bin for plans of `horizon` nodes of `formulation`.
[[nodiscard]] Json plans_header(const mpc::Formulation& formulation, int horizon);

class PlansFile {
 public:
  // Creates `path` with the header of plans of `horizon` nodes of `formulation` (which must
  // outlive the file).
  [[nodiscard]] static Result<PlansFile> create(const std::filesystem::path& path,
                                                const mpc::Formulation& formulation, int horizon);

  // Appends the record of `plan`, solved on `problem` (whose nodes hold its contact modes). No
  // allocation.
  void write(const solver::Plan& plan, const ocp::Problem& problem);

  [[nodiscard]] StreamFile& file() { return file_; }
  [[nodiscard]] const StreamFile& file() const { return file_; }

 private:
  PlansFile(StreamFile file, const mpc::Formulation& formulation, int horizon);
  StreamFile file_;
  mpc::PlanPrediction prediction_;
  std::vector<double> record_;
};

}  // namespace ffmpc::experiment
