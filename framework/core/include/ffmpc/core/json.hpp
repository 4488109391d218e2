#pragma once
// JSON text helpers shared by every writer of JSON (summary.json, study.json, `--json` output),
// and a reader for the files ffmpc reads back (a study's snapshot.json and its runs'
// summary.json).

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "ffmpc/core/error.hpp"

namespace ffmpc {

// `text` as a JSON string literal, quotes included: `"`, `\` and control characters escaped.
[[nodiscard]] std::string json_string(std::string_view text);

// A parsed JSON value. Numbers are doubles (strtod: a number written in its shortest round-trip
// form reads back to the same double). Objects keep their keys sorted; a repeated key is an
// error of the parser.
class JsonValue {
 public:
  using Array = std::vector<JsonValue>;
  using Object = std::map<std::string, JsonValue, std::less<>>;

  JsonValue() = default;
  explicit JsonValue(bool b) : value_(b) {}
  explicit JsonValue(double x) : value_(x) {}
  explicit JsonValue(std::string s) : value_(std::move(s)) {}
  explicit JsonValue(Array a) : value_(std::make_shared<const Array>(std::move(a))) {}
  explicit JsonValue(Object o) : value_(std::make_shared<const Object>(std::move(o))) {}

  [[nodiscard]] bool is_null() const { return std::holds_alternative<std::monostate>(value_); }
  [[nodiscard]] const bool* boolean() const { return std::get_if<bool>(&value_); }
  [[nodiscard]] const double* number() const { return std::get_if<double>(&value_); }
  [[nodiscard]] const std::string* string() const { return std::get_if<std::string>(&value_); }
  [[nodiscard]] const Array* array() const;
  [[nodiscard]] const Object* object() const;
  // The member `key` of an object; nullptr when this is not an object or has no such key.
  [[nodiscard]] const JsonValue* find(std::string_view key) const;

 private:
  std::variant<std::monostate, bool, double, std::string, std::shared_ptr<const Array>,
               std::shared_ptr<const Object>>
      value_;
};

// Parses `text`; the error names `file`, the line and the column.
[[nodiscard]] Result<JsonValue> parse_json(std::string_view text, const std::string& file);

}  // namespace ffmpc
