#include "ffmpc/core/json.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <fstream>
#include <sstream>

#include "ffmpc/core/atomic_file.hpp"

namespace ffmpc {

std::string dump_json(const Json& value, int indent) {
  return value.dump(indent, ' ', false, Json::error_handler_t::replace);
}

Status write_json(const std::filesystem::path& path, const Json& value) {
  return write_file_atomically(path, dump_json(value) + '\n');
}

Result<Json> parse_json(std::string_view text, const std::string& file) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is the 1-based offset of the last character read: the line and column of an editor.
    int line = 1, column = 0;
    for (std::size_t k = 0; k < e.byte && k < text.size(); ++k) {
      if (text[k] == '\n') {
        ++line;
        column = 0;
      } else {
        ++column;
      }
    }
    // nlohmann's message is "[json.exception.parse_error.101] parse error at line L, column C:
    // <what>"; the position goes into Error::at.
    std::string what = e.what();
    if (const auto colon = what.find(": "); colon != std::string::npos) what.erase(0, colon + 2);
    return std::unexpected(Error(ErrorKind::parse, fmt::format("invalid JSON: {}", what))
                               .at(file, line, std::max(column, 1)));
  }
}

Result<Json> read_json(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::unexpected(io_error("read", path, errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return std::unexpected(io_error("read", path, errno));
  return parse_json(text.str(), path.string());
}

}  // namespace ffmpc
