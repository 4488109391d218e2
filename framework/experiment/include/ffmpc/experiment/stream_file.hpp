#pragma once
// A result file written as the run goes (log.csv, timing.csv, plans.bin): a header line, then
// records appended to a buffer that is written out when it is large, so that a crashed run keeps
// what was written. The first failed write is kept and returned by every later flush, status and
// sync, so that no record is silently lost.
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "ffmpc/core/error.hpp"

namespace ffmpc::experiment {

class StreamFile {
 public:
  // Creates (truncates) `path` and starts it with `header` and a newline; fails with an io error
  // naming it.
  [[nodiscard]] static Result<StreamFile> create(const std::filesystem::path& path,
                                                 std::string_view header);
  StreamFile(StreamFile&&) noexcept;
  StreamFile& operator=(StreamFile&&) noexcept;
  StreamFile(const StreamFile&) = delete;
  StreamFile& operator=(const StreamFile&) = delete;
  ~StreamFile();

  // The record being built; end_record() ends it and writes out when the buffer is large,
  // end_line() ends it with a newline (a CSV row).
  [[nodiscard]] std::string& buffer() { return buffer_; }
  void end_record();
  void end_line() {
    buffer_ += '\n';
    end_record();
  }
  // Writes the buffer and flushes the file.
  [[nodiscard]] Status flush();
  // The first write error, if any (set by end_record's writes too).
  [[nodiscard]] Status status() const;
  // flush, then fsync: the records are on disk.
  [[nodiscard]] Status sync();
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  StreamFile(std::filesystem::path path, std::FILE* file);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;  // owned
  std::string buffer_;
  std::optional<Error> error_;
};

}  // namespace ffmpc::experiment
