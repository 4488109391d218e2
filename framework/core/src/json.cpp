#include "ffmpc/core/json.hpp"

#include <fmt/format.h>

#include <cstdlib>

namespace ffmpc {

std::string json_string(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(static_cast<unsigned char>(c)));
        } else {
          out += c;
        }
    }
  }
  out += '"';
  return out;
}

}  // namespace ffmpc

namespace ffmpc {

const JsonValue::Array* JsonValue::array() const {
  const auto* a = std::get_if<std::shared_ptr<const Array>>(&value_);
  return a != nullptr ? a->get() : nullptr;
}

const JsonValue::Object* JsonValue::object() const {
  const auto* o = std::get_if<std::shared_ptr<const Object>>(&value_);
  return o != nullptr ? o->get() : nullptr;
}

const JsonValue* JsonValue::find(std::string_view key) const {
  const Object* o = object();
  if (o == nullptr) return nullptr;
  const auto it = o->find(key);
  return it == o->end() ? nullptr : &it->second;
}

namespace {

// Recursive descent over RFC 8259; depth-bounded so that a hostile file cannot overflow the
// stack.
class JsonParser {
 public:
  JsonParser(std::string_view text, const std::string& file) : s_(text), file_(file) {}

  Result<JsonValue> document() {
    auto v = value(0);
    if (!v) return v;
    skip();
    if (i_ != s_.size()) return error("unexpected text after the JSON value");
    return v;
  }

 private:
  static constexpr int max_depth = 64;

  std::unexpected<Error> error(std::string_view what) const {
    int line = 1, column = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return std::unexpected(
        Error(ErrorKind::parse, fmt::format("invalid JSON: {}", what)).at(file_, line, column));
  }
  void skip() {
    while (i_ < s_.size() &&
           (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\t' || s_[i_] == '\r')) {
      ++i_;
    }
  }
  bool literal(std::string_view word) {
    if (s_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }

  Result<JsonValue> value(int depth) {
    if (depth > max_depth) return error("nested too deeply");
    skip();
    if (i_ >= s_.size()) return error("unexpected end of the file");
    const char c = s_[i_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') {
      auto s = string();
      if (!s) return std::unexpected(std::move(s.error()));
      return JsonValue(std::move(*s));
    }
    if (literal("true")) return JsonValue(true);
    if (literal("false")) return JsonValue(false);
    if (literal("null")) return JsonValue();
    return number();
  }

  Result<JsonValue> number() {
    const std::size_t start = i_;
    if (i_ < s_.size() && s_[i_] == '-') ++i_;
    const auto digits = [&] {
      const std::size_t from = i_;
      while (i_ < s_.size() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
      return i_ > from;
    };
    if (!digits()) return error("expected a value");
    if (i_ < s_.size() && s_[i_] == '.') {
      ++i_;
      if (!digits()) return error("expected a digit after '.'");
    }
    if (i_ < s_.size() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (i_ < s_.size() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (!digits()) return error("expected a digit in the exponent");
    }
    const std::string text(s_.substr(start, i_ - start));
    return JsonValue(std::strtod(text.c_str(), nullptr));
  }

  Result<std::string> string() {
    ++i_;  // the opening quote
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      const char c = s_[i_++];
      if (static_cast<unsigned char>(c) < 0x20) return error("a control character in a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) break;
      const char e = s_[i_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) return error("a short \\u escape");
          const std::string hex(s_.substr(i_, 4));
          char* end = nullptr;
          const unsigned long code = std::strtoul(hex.c_str(), &end, 16);
          if (end != hex.c_str() + 4) return error("a bad \\u escape");
          i_ += 4;
          // UTF-8 of the code unit (surrogate pairs are not combined: ffmpc writes none).
          if (code < 0x80) {
            out += static_cast<char>(code);
          } else if (code < 0x800) {
            out += static_cast<char>(0xC0 | (code >> 6));
            out += static_cast<char>(0x80 | (code & 0x3F));
          } else {
            out += static_cast<char>(0xE0 | (code >> 12));
            out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
            out += static_cast<char>(0x80 | (code & 0x3F));
          }
          break;
        }
        default: return error("an unknown escape in a string");
      }
    }
    if (i_ >= s_.size()) return error("a string without its closing quote");
    ++i_;
    return out;
  }

  Result<JsonValue> array(int depth) {
    ++i_;
    JsonValue::Array out;
    skip();
    if (i_ < s_.size() && s_[i_] == ']') {
      ++i_;
      return JsonValue(std::move(out));
    }
    for (;;) {
      auto v = value(depth + 1);
      if (!v) return v;
      out.push_back(std::move(*v));
      skip();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return JsonValue(std::move(out));
      }
      return error("expected ',' or ']'");
    }
  }

  Result<JsonValue> object(int depth) {
    ++i_;
    JsonValue::Object out;
    skip();
    if (i_ < s_.size() && s_[i_] == '}') {
      ++i_;
      return JsonValue(std::move(out));
    }
    for (;;) {
      skip();
      if (i_ >= s_.size() || s_[i_] != '"') return error("expected a key");
      const std::size_t at = i_;
      auto key = string();
      if (!key) return std::unexpected(std::move(key.error()));
      skip();
      if (i_ >= s_.size() || s_[i_] != ':') return error("expected ':'");
      ++i_;
      auto v = value(depth + 1);
      if (!v) return v;
      if (out.contains(*key)) {
        i_ = at;
        return error(fmt::format("the key \"{}\" is repeated", *key));
      }
      out.emplace(std::move(*key), std::move(*v));
      skip();
      if (i_ < s_.size() && s_[i_] == ',') {
        ++i_;
        continue;
      }
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return JsonValue(std::move(out));
      }
      return error("expected ',' or '}'");
    }
  }

  std::string_view s_;
  const std::string& file_;
  std::size_t i_ = 0;
};

}  // namespace

Result<JsonValue> parse_json(std::string_view text, const std::string& file) {
  return JsonParser(text, file).document();
}

}  // namespace ffmpc
