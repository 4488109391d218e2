#pragma once
// JSON text helpers shared by every writer of JSON (summary.json, study.json, `--json` output).

#include <string>
#include <string_view>

namespace ffmpc {

// `text` as a JSON string literal, quotes included: `"`, `\` and control characters escaped.
[[nodiscard]] std::string json_string(std::string_view text);

}  // namespace ffmpc
