#pragma once
// Reading plans.bin, the MPC's predictions of a run (`[log] plans = true`; its format is in
// docs/run_files.md): one JSON header line, then one record of little-endian float64 per solve.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "ffmpc/core/error.hpp"
#include "ffmpc/core/json.hpp"

namespace ffmpc::app {

struct RecordedPlans {
  Json header;
  int nodes = 0;  // N + 1
  int nq = 0;
  std::size_t record_doubles = 0;  // 1 + nodes * (7 + nq)
  std::vector<double> values;      // records one after the other
  std::size_t dropped_bytes = 0;   // a trailing partial record (a crashed run), not in `values`

  [[nodiscard]] std::size_t records() const { return values.size() / record_doubles; }
  // The record's start time, and node k's time, contact position (3) and contact force (3).
  [[nodiscard]] double start_time(std::size_t record) const {
    return values[record * record_doubles];
  }
  [[nodiscard]] const double* node(std::size_t record, int k) const {
    return values.data() + record * record_doubles + 1 + static_cast<std::size_t>(k) * (7 + nq);
  }
};

// The errors name the file: not a plans file, a version this ffmpc does not read, sizes that do
// not match the record's column names.
[[nodiscard]] Result<RecordedPlans> read_plans(const std::filesystem::path& path);

}  // namespace ffmpc::app
