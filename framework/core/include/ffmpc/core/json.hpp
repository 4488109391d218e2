#pragma once
// The JSON of every file ffmpc writes and reads (summary.json, study.json, snapshot.json,
// `--json` output): nlohmann-json values whose objects keep their keys in insertion order, so
// that a file lists its keys in the order the writer added them and a file read back and written
// again is the same.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "ffmpc/core/error.hpp"

namespace ffmpc {

using Json = nlohmann::ordered_json;

// `value` as JSON text, pretty-printed with `indent` spaces per level (-1: on one line). NaN and
// infinities are written as null (JSON has neither); a string that is not valid UTF-8 (a path
// made of arbitrary bytes) gets U+FFFD for each invalid byte, so that the text is always JSON.
[[nodiscard]] std::string dump_json(const Json& value, int indent = 2);

// dump_json(value) and a newline, written with write_file_atomically.
[[nodiscard]] Status write_json(const std::filesystem::path& path, const Json& value);

// Parses `text`; the error names `file`, the line and the column where the parser stopped.
[[nodiscard]] Result<Json> parse_json(std::string_view text, const std::string& file);

// The file at `path`, parsed; an io error when it cannot be read.
[[nodiscard]] Result<Json> read_json(const std::filesystem::path& path);

}  // namespace ffmpc
