#include "ffmpc/core/atomic_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace ffmpc {
namespace {

// Closes the descriptor and removes the temporary file unless the rename took it.
class TemporaryFile {
 public:
  TemporaryFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  TemporaryFile(TemporaryFile&& o) noexcept
      : fd_(std::exchange(o.fd_, -1)), path_(std::exchange(o.path_, {})) {}
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  // Closes the descriptor; the errno of a failed close, else 0.
  int close() {
    const int rc = ::close(std::exchange(fd_, -1));
    return rc == 0 ? 0 : errno;
  }
  void renamed() { path_.clear(); }

 private:
  int fd_;
  std::string path_;
};

// A name no other writer uses (this process's id and a counter); O_EXCL refuses a leftover of a
// crashed process with the same id, and the next counter value is tried.
Result<TemporaryFile> create_temporary(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  for (int attempt = 0; attempt < 100; ++attempt) {
    std::filesystem::path tmp = path;
    tmp.replace_filename(fmt::format(".{}.tmp.{}.{}", path.filename().string(), ::getpid(),
                                     counter.fetch_add(1, std::memory_order_relaxed)));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return TemporaryFile(fd, tmp.string());
    if (errno != EEXIST)
      return std::unexpected(io_error("create a temporary file for", path, errno));
  }
  return std::unexpected(io_error("create a temporary file for", path, EEXIST));
}

// fsync of the folder makes the rename durable; a file system that cannot sync a folder says
// EINVAL, which leaves nothing to do.
int sync_folder(const std::filesystem::path& folder) {
  const int fd = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return errno;
  const int rc = ::fsync(fd) == 0 || errno == EINVAL ? 0 : errno;
  ::close(fd);
  return rc;
}

}  // namespace

Error io_error(std::string_view what, const std::filesystem::path& path, int errnum) {
  return Error(ErrorKind::io,
               fmt::format("cannot {} '{}': {}", what, path.string(), std::strerror(errnum)));
}

Status write_file_atomically(const std::filesystem::path& path, std::string_view contents) {
  auto tmp = create_temporary(path);
  if (!tmp) return std::unexpected(std::move(tmp.error()));
  const char* data = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp->fd(), data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return std::unexpected(io_error("write", path, errno));
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(tmp->fd()) != 0) return std::unexpected(io_error("write", path, errno));
  if (const int err = tmp->close(); err != 0) return std::unexpected(io_error("write", path, err));
  if (::rename(tmp->path().c_str(), path.c_str()) != 0) {
    return std::unexpected(io_error("write", path, errno));
  }
  tmp->renamed();
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  if (const int err = sync_folder(folder); err != 0) {
    return std::unexpected(io_error("write", path, err));
  }
  return {};
}

}  // namespace ffmpc
