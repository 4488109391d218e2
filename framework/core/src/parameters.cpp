#include "ffmpc/core/parameters.hpp"

#include <fmt/format.h>

#include <cmath>

namespace ffmpc {

namespace {

std::string values_phrase(int n) {
  return n == 1 ? "1 value" : fmt::format("{} values", n);
}

// "3", "1 or 3", "2, 3 or 4".
std::string sizes_phrase(const std::vector<int>& sizes) {
  std::string out;
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (i > 0) out += i + 1 == sizes.size() ? " or " : ", ";
    out += std::to_string(sizes[i]);
  }
  return out;
}

// A Markdown cell: '|' would end the cell.
std::string cell(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

Status KeyRule::check_size(const ConfigView& view, std::size_t size) const {
  if (sizes.empty()) return {};
  for (int s : sizes) {
    if (static_cast<std::size_t>(s) == size) return {};
  }
  const std::string needs =
      sizes.size() == 1 ? values_phrase(sizes[0]) : fmt::format("{} values", sizes_phrase(sizes));
  return std::unexpected(
      view.error(name, fmt::format("needs {}{}, got {}", needs,
                                   broadcast ? " (1: the same for every entry)" : "", size)));
}

namespace detail {

std::string toml_number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (std::isnan(value)) return "nan";
  std::string out = fmt::format("{}", value);
  // A TOML float needs a point or an exponent.
  if (out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}

std::string toml_string(std::string_view value) {
  std::string out = "\"";
  for (char c : value) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string array_type(std::string_view element, const KeyRule& rule) {
  return fmt::format("{}[{}]", element, sizes_phrase(rule.sizes));
}

}  // namespace detail

std::string ValueTraits<std::string>::type(const KeyRule& r) {
  if (r.choices.empty()) return "string";
  std::string out;
  for (const std::string& c : r.choices) out += (out.empty() ? "" : " | ") + detail::toml_string(c);
  return out;
}

Result<std::string> ValueTraits<std::string>::read(const ConfigView& v, const KeyRule& r,
                                                   const std::string* fallback) {
  if (r.choices.empty()) return fallback ? v.get_string(r.name, *fallback) : v.get_string(r.name);
  const std::vector<std::string_view> choices(r.choices.begin(), r.choices.end());
  return fallback ? v.get_choice(r.name, choices, *fallback) : v.get_choice(r.name, choices);
}

std::string markdown_table(const KeyList& keys) {
  std::string out =
      "| key | type | default | bounds | unit | description |\n"
      "|---|---|---|---|---|---|\n";
  for (const KeyInfo& k : keys) {
    const std::string fallback =
        k.required ? "required" : (k.default_value.empty() ? "" : "`" + k.default_value + "`");
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.key, cell(k.type), cell(fallback),
                       cell(k.bounds), cell(k.unit), cell(k.doc));
  }
  return out;
}

}  // namespace ffmpc
