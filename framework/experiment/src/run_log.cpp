#include "ffmpc/experiment/run_log.hpp"

#include <unistd.h>

#include <array>
#include <cassert>
#include <cerrno>
#include <charconv>
#include <cmath>

#include "ffmpc/core/atomic_file.hpp"

namespace ffmpc::experiment {
namespace {

constexpr std::size_t kWriteThreshold = 1 << 16;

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

CsvFile::CsvFile(std::filesystem::path path, std::FILE* file)
    : path_(std::move(path)), file_(file) {
  buffer_.reserve(2 * kWriteThreshold);
}

CsvFile::CsvFile(CsvFile&& other) noexcept
    : path_(std::move(other.path_)),
      file_(std::exchange(other.file_, nullptr)),
      buffer_(std::move(other.buffer_)),
      error_(std::move(other.error_)) {}

CsvFile& CsvFile::operator=(CsvFile&& other) noexcept {
  if (this != &other) {
    if (file_ != nullptr) {
      (void)flush();
      std::fclose(file_);
    }
    path_ = std::move(other.path_);
    file_ = std::exchange(other.file_, nullptr);
    buffer_ = std::move(other.buffer_);
    error_ = std::move(other.error_);
  }
  return *this;
}

CsvFile::~CsvFile() {
  if (file_ == nullptr) return;
  (void)flush();
  std::fclose(file_);
}

Result<CsvFile> CsvFile::create(const std::filesystem::path& path, std::string_view header) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return std::unexpected(io_error("create", path, errno));
  CsvFile csv(path, file);
  csv.buffer_.append(header);
  csv.end_row();
  return csv;
}

void CsvFile::end_row() {
  buffer_ += '\n';
  if (buffer_.size() >= kWriteThreshold) (void)flush();
}

Status CsvFile::flush() {
  assert(file_ != nullptr);
  if (error_) return std::unexpected(*error_);
  errno = 0;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size() &&
                  std::fflush(file_) == 0;
  buffer_.clear();
  if (!ok) error_ = io_error("write", path_, errno != 0 ? errno : EIO);
  return status();
}

Status CsvFile::status() const {
  if (error_) return std::unexpected(*error_);
  return {};
}

Status CsvFile::sync() {
  if (auto s = flush(); !s) return s;
  if (::fsync(::fileno(file_)) != 0) error_ = io_error("write", path_, errno);
  return status();
}

Result<RunLog> RunLog::create(const std::filesystem::path& directory, int nq, int nv, int nu) {
  auto log = CsvFile::create(directory / "log.csv", log_header(nq, nv, nu));
  if (!log) return std::unexpected(log.error());
  auto timing = CsvFile::create(directory / "timing.csv", "t,solve_ms,sqp_iterations,kkt");
  if (!timing) return std::unexpected(timing.error());
  return RunLog(std::move(*log), std::move(*timing));
}

void RunLog::write(const LogRow& r) {
  if (!log_) return;
  std::string& out = log_->row();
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
  log_->end_row();
}

void RunLog::write_timing(double t, double solve_seconds, int iterations, double kkt) {
  if (!timing_) return;
  std::string& out = timing_->row();
  append_number(out, t);
  out += ',';
  append_number(out, 1e3 * solve_seconds);
  out += ',';
  out += std::to_string(iterations);
  out += ',';
  append_number(out, kkt);
  timing_->end_row();
}

Status RunLog::flush() {
  if (!log_) return {};
  if (auto s = log_->flush(); !s) return s;
  return timing_->flush();
}

Status RunLog::status() const {
  if (!log_) return {};
  if (auto s = log_->status(); !s) return s;
  return timing_->status();
}

Status RunLog::sync() {
  if (!log_) return {};
  if (auto s = log_->sync(); !s) return s;
  return timing_->sync();
}

}  // namespace ffmpc::experiment
