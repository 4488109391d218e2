#include "ffmpc/experiment/stream_file.hpp"

#include <unistd.h>

#include <cassert>
#include <cerrno>
#include <utility>

#include "ffmpc/core/atomic_file.hpp"

namespace ffmpc::experiment {
namespace {

constexpr std::size_t kWriteThreshold = 1 << 16;

}  // namespace

StreamFile::StreamFile(std::filesystem::path path, std::FILE* file)
    : path_(std::move(path)), file_(file) {
  buffer_.reserve(2 * kWriteThreshold);
}

StreamFile::StreamFile(StreamFile&& other) noexcept
    : path_(std::move(other.path_)),
      file_(std::exchange(other.file_, nullptr)),
      buffer_(std::move(other.buffer_)),
      error_(std::move(other.error_)) {}

StreamFile& StreamFile::operator=(StreamFile&& other) noexcept {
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

StreamFile::~StreamFile() {
  if (file_ == nullptr) return;
  (void)flush();
  std::fclose(file_);
}

Result<StreamFile> StreamFile::create(const std::filesystem::path& path, std::string_view header) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return std::unexpected(io_error("create", path, errno));
  // Unbuffered: the records are buffered here, and stdio then never allocates a buffer of its
  // own at the first write, during the run.
  std::setvbuf(file, nullptr, _IONBF, 0);
  StreamFile out(path, file);
  out.buffer_.append(header);
  out.end_line();
  return out;
}

void StreamFile::end_record() {
  if (buffer_.size() >= kWriteThreshold) (void)flush();
}

Status StreamFile::flush() {
  assert(file_ != nullptr);
  if (error_) return std::unexpected(*error_);
  errno = 0;
  const bool ok = std::fwrite(buffer_.data(), 1, buffer_.size(), file_) == buffer_.size() &&
                  std::fflush(file_) == 0;
  buffer_.clear();
  if (!ok) error_ = io_error("write", path_, errno != 0 ? errno : EIO);
  return status();
}

Status StreamFile::status() const {
  if (error_) return std::unexpected(*error_);
  return {};
}

Status StreamFile::sync() {
  if (auto s = flush(); !s) return s;
  if (::fsync(::fileno(file_)) != 0) error_ = io_error("write", path_, errno);
  return status();
}

}  // namespace ffmpc::experiment
