#pragma once
// A small JSON reader for the tests: enough to check study.json from the outside, independently
// of the writer.
#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace ffmpc::test {

struct Json {
  using Array = std::vector<Json>;
  using Object = std::map<std::string, Json>;
  std::variant<std::nullptr_t, bool, double, std::string, std::shared_ptr<Array>,
               std::shared_ptr<Object>>
      value;

  [[nodiscard]] bool is_null() const { return std::holds_alternative<std::nullptr_t>(value); }
  [[nodiscard]] bool is_object() const {
    return std::holds_alternative<std::shared_ptr<Object>>(value);
  }
  [[nodiscard]] double number() const { return std::get<double>(value); }
  [[nodiscard]] bool boolean() const { return std::get<bool>(value); }
  [[nodiscard]] const std::string& string() const { return std::get<std::string>(value); }
  [[nodiscard]] const Array& array() const { return *std::get<std::shared_ptr<Array>>(value); }
  [[nodiscard]] const Object& object() const { return *std::get<std::shared_ptr<Object>>(value); }
  [[nodiscard]] bool has(const std::string& key) const {
    return is_object() && object().contains(key);
  }
  [[nodiscard]] const Json& operator[](const std::string& key) const {
    const auto& o = object();
    const auto it = o.find(key);
    if (it == o.end()) throw std::runtime_error("missing key '" + key + "'");
    return it->second;
  }
};

class JsonParser {
 public:
  explicit JsonParser(std::string_view text) : s_(text) {}
  Json parse() {
    Json v = value();
    skip();
    if (i_ != s_.size()) fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("JSON: " + what + " at offset " + std::to_string(i_));
  }
  void skip() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  bool eat(char c) {
    skip();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c)) fail(std::string("expected '") + c + "'");
  }
  std::string string_literal() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c == '\\') {
        if (i_ >= s_.size()) fail("bad escape");
        const char e = s_[i_++];
        switch (e) {
          case 'n': c = '\n'; break;
          case 't': c = '\t'; break;
          case 'u':
            c = static_cast<char>(std::strtol(std::string(s_.substr(i_, 4)).c_str(), nullptr, 16));
            i_ += 4;
            break;
          default: c = e;
        }
      }
      out += c;
    }
    expect('"');
    return out;
  }
  Json value() {
    skip();
    if (i_ >= s_.size()) fail("unexpected end");
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      auto object = std::make_shared<Json::Object>();
      if (!eat('}')) {
        do {
          skip();
          std::string key = string_literal();
          expect(':');
          (*object)[key] = value();
        } while (eat(','));
        expect('}');
      }
      return Json{object};
    }
    if (c == '[') {
      ++i_;
      auto array = std::make_shared<Json::Array>();
      if (!eat(']')) {
        do array->push_back(value());
        while (eat(','));
        expect(']');
      }
      return Json{array};
    }
    if (c == '"') return Json{string_literal()};
    for (const auto& [word, v] : {std::pair<std::string_view, Json>{"null", Json{nullptr}},
                                  {"true", Json{true}},
                                  {"false", Json{false}}}) {
      if (s_.substr(i_, word.size()) == word) {
        i_ += word.size();
        return v;
      }
    }
    const std::string rest(s_.substr(i_, 40));
    char* end = nullptr;
    const double number = std::strtod(rest.c_str(), &end);
    if (end == rest.c_str()) fail("not a value");
    i_ += static_cast<std::size_t>(end - rest.c_str());
    return Json{number};
  }
  std::string_view s_;
  std::size_t i_ = 0;
};

inline Json parse_json(std::string_view text) {
  return JsonParser(text).parse();
}

}  // namespace ffmpc::test
