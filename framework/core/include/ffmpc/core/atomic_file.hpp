#pragma once
// Result files that are either whole or absent: write_file_atomically writes to a temporary file
// beside `path`, checks every write and the close, fsyncs, renames it over `path` and fsyncs the
// folder, so that a crash, a full disk or a killed process leaves the previous file (or none),
// never a truncated one.
#include <filesystem>
#include <string_view>

#include "ffmpc/core/error.hpp"

namespace ffmpc {

// Fails with an io error naming `path` and the system's reason ("cannot write 'x': File too
// large"); the temporary file is removed and `path` is left as it was.
[[nodiscard]] Status write_file_atomically(const std::filesystem::path& path,
                                           std::string_view contents);

// The io error of a failed system call on `path` ("cannot <what> '<path>': <strerror(errnum)>").
[[nodiscard]] Error io_error(std::string_view what, const std::filesystem::path& path, int errnum);

}  // namespace ffmpc
