#include "ffmpc/experiment/run_log.hpp"

#include <array>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cmath>

#include "ffmpc/core/try.hpp"

namespace ffmpc::experiment {
namespace {

void append_vector(std::string& out, const Eigen::VectorXd& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    append_number(out, v[i]);
    out += ',';
  }
}

void append_names(std::string& out, std::string_view prefix, int n) {
  for (int i = 0; i < n; ++i) {
    out += prefix;
    out += std::to_string(i);
    out += ',';
  }
}

}  // namespace

std::string log_header(int nq, int nv, int nu) {
  std::string h = "t,";
  append_names(h, "q_", nq);
  append_names(h, "v_", nv);
  append_names(h, "tau_des_", nu);
  append_names(h, "tau_meas_", nu);
  append_names(h, "tau_requested_", nu);
  h += "lambda_true_z,lambda_meas_z,lambda_ref_z,p_x,p_y,p_z,pref_x,pref_y,pref_z,"
       "push_force_x,push_force_y,push_force_z,push_torque_x,push_torque_y,push_torque_z,"
       "sqp_iterations,kkt";
  return h;
}

void append_number(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
    return;
  }
  if (value == 0.0) value = 0.0;  // "-0" and "0" are the same number in a log
  std::array<char, 32> buf{};
  const auto [end, ec] =
      std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::general);
  assert(ec == std::errc());
  out.append(buf.data(), end);
}

Result<RunLog> RunLog::create(const std::filesystem::path& directory, int nq, int nv, int nu) {
  auto log = StreamFile::create(directory / "log.csv", log_header(nq, nv, nu));
  if (!log) return std::unexpected(log.error());
  auto timing = StreamFile::create(directory / "timing.csv", "t,solve_ms,sqp_iterations,kkt");
  if (!timing) return std::unexpected(timing.error());
  return RunLog(std::move(*log), std::move(*timing));
}

void RunLog::write(const LogRow& r) {
  if (!log_) return;
  std::string& out = log_->buffer();
  append_number(out, r.t);
  out += ',';
  append_vector(out, r.q);
  append_vector(out, r.v);
  append_vector(out, r.tau_des);
  append_vector(out, r.tau_meas);
  append_vector(out, r.tau_requested);
  for (const double x :
       {r.lambda_true_z, r.lambda_meas_z, r.lambda_ref_z, r.p.x(), r.p.y(), r.p.z(), r.p_ref.x(),
        r.p_ref.y(), r.p_ref.z(), r.push_force.x(), r.push_force.y(), r.push_force.z(),
        r.push_torque.x(), r.push_torque.y(), r.push_torque.z()}) {
    append_number(out, x);
    out += ',';
  }
  out += std::to_string(r.sqp_iterations);
  out += ',';
  append_number(out, r.kkt);
  log_->end_line();
}

void RunLog::write_timing(double t, double solve_seconds, int iterations, double kkt) {
  if (!timing_) return;
  std::string& out = timing_->buffer();
  append_number(out, t);
  out += ',';
  append_number(out, 1e3 * solve_seconds);
  out += ',';
  out += std::to_string(iterations);
  out += ',';
  append_number(out, kkt);
  timing_->end_line();
}

Status RunLog::log_plans(const mpc::Controller& controller) {
  assert(log_ && !plans_);
  plans_ = FFMPC_TRY(PlansFile::create(log_->path().parent_path() / "plans.bin",
                                       controller.formulation(), controller.problem().horizon()));
  return {};
}

Status RunLog::flush() {
  if (!log_) return {};
  FFMPC_TRY(log_->flush());
  FFMPC_TRY(timing_->flush());
  return plans_ ? plans_->file().flush() : Status{};
}

Status RunLog::status() const {
  if (!log_) return {};
  FFMPC_TRY(log_->status());
  FFMPC_TRY(timing_->status());
  return plans_ ? plans_->file().status() : Status{};
}

Status RunLog::sync() {
  if (!log_) return {};
  FFMPC_TRY(log_->sync());
  FFMPC_TRY(timing_->sync());
  return plans_ ? plans_->file().sync() : Status{};
}

void LogSettings::declare(Declaration<LogSettings>& d) {
  d.key("plans", &LogSettings::plans)
      .doc(
          "write each solve's predicted trajectory to plans.bin (docs/run_files.md; ffmpc run "
          "only: a study's runs and a split run do not log plans)");
}

Result<LogSettings> read_log_settings(const ConfigView& root) {
  const std::optional<ConfigView> view = FFMPC_TRY(root.optional_table("log"));
  if (!view) return LogSettings{};
  const LogSettings s = FFMPC_TRY(parse<LogSettings>(*view));
  FFMPC_TRY(view->finish());
  return s;
}

}  // namespace ffmpc::experiment
