#pragma once
// The tests read the JSON ffmpc writes with nlohmann-json: a parse failure is a test failure
// naming the file, and a key is found by name in document order.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <string_view>

namespace ffmpc::test {

using Json = nlohmann::ordered_json;

// `text` parsed; null and a test failure naming `what` (a file) when it is not JSON.
inline Json parse_json(const std::string& text, const std::string& what = "JSON text") {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    ADD_FAILURE() << what << ": " << e.what();
    return nullptr;
  }
}

inline Json read_json(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << "cannot read " << file;
    return nullptr;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json(text.str(), file.string());
}

// The value of the first member named `key` in document order, depth first (nullptr if none).
inline const Json* find_key(const Json& j, std::string_view key) {
  if (j.is_object()) {
    for (const auto& [k, v] : j.items()) {
      if (k == key) return &v;
      if (const Json* found = find_key(v, key)) return found;
    }
  } else if (j.is_array()) {
    for (const Json& v : j) {
      if (const Json* found = find_key(v, key)) return found;
    }
  }
  return nullptr;
}

// A pointer into a temporary would dangle: keep the parsed value in a variable.
const Json* find_key(Json&& j, std::string_view key) = delete;

// The number (or boolean, as 1 or 0) of the first member named `key`; NaN and a test failure
// when there is none.
inline double number_at(const Json& j, std::string_view key) {
  const Json* v = find_key(j, key);
  if (v == nullptr || !(v->is_number() || v->is_boolean())) {
    ADD_FAILURE() << "no number " << key << " in " << j.dump();
    return std::numeric_limits<double>::quiet_NaN();
  }
  return v->is_boolean() ? (v->get<bool>() ? 1.0 : 0.0) : v->get<double>();
}

}  // namespace ffmpc::test
