#pragma once
// Declared parameters: the keys of a config table, declared once, each bound to a member of a
// parameter struct with its type, default (the member's initial value), bounds, unit, a one-line
// doc and, for arrays, a size rule. parse<P>(view) reads the table through ConfigView's getters,
// so an error names file:line:col and the key path and every declared key counts as read;
// keys<P>() lists the declaration (what `ffmpc config-reference` prints, docs/config.md).
//
//   struct Parameters {
//     double stiffness = 1e4;
//     Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
//     static void declare(ffmpc::Declaration<Parameters>& d) {
//       d.key("stiffness", &Parameters::stiffness).bounds(ffmpc::non_negative()).unit("N/m")
//           .doc("spring constant K");
//       d.key("normal", &Parameters::normal).doc("contact normal, world axes");
//       d.check([](const ffmpc::ConfigView& view, Parameters& p) -> ffmpc::Status { ... });
//     }
//   };
//   registry.add<ContactModel>("mine", make_mine, ffmpc::keys<Parameters>());
//   // in make_mine:  const Parameters p = FFMPC_TRY(ffmpc::parse<Parameters>(view));
//
// Member types: bool, int, std::int64_t, double, std::string (with .choices()),
// std::filesystem::path (an existing file, ConfigView::get_existing_path), std::vector of bool,
// int64, double or string, fixed-size and dynamic Eigen vectors of double, std::optional of any
// of these (absent: nullopt), and a struct with its own declare() (a sub-table; std::optional of
// it when the sub-table may be absent, std::vector of it for an array of tables [[key]],
// std::map<std::string, it> for a table of such tables by name, `key.<name>.x`).

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/core/error.hpp"
#include "ffmpc/core/try.hpp"

namespace ffmpc {

// One declared key as the reference lists it.
struct KeyInfo {
  std::string key;            // inside its table: "radius", "circle.radius", "phase[].name"
  std::string type;           // "float", "int", "bool", "string", "float[3]", "\"a\" | \"b\"", ...
  std::string default_value;  // TOML text; empty when required or when absence means "off"
  bool required = false;
  std::string bounds;  // Bounds::describe(), or empty
  std::string unit;
  std::string doc;
};
using KeyList = std::vector<KeyInfo>;

// What a key's reader needs besides the view: the declared attributes.
struct KeyRule {
  std::string name;
  Bounds bounds;
  bool has_bounds = false;
  bool required = false;
  std::vector<int> sizes;            // allowed array sizes; empty: any
  bool broadcast = false;            // a fixed-size vector also takes 1 value, for every entry
  std::vector<std::string> choices;  // allowed strings; empty: any
  bool normalized = false;           // a direction: not zero, divided by its norm

  // "needs 3 values, got 2" at the key when `size` breaks the size rule.
  [[nodiscard]] Status check_size(const ConfigView& view, std::size_t size) const;
};

template <class T>
struct ValueTraits;

namespace detail {
template <class T>
concept Declared = requires {
  &T::declare;
};
[[nodiscard]] std::string toml_number(double value);
[[nodiscard]] std::string toml_string(std::string_view value);
template <class T>
[[nodiscard]] std::string toml_array(const std::vector<T>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i == 0 ? "" : ", ") + ValueTraits<T>::text(values[i]);
  }
  return out + "]";
}
[[nodiscard]] std::string array_type(std::string_view element, const KeyRule& rule);
// An absent key's value: `fallback`; the key is marked as asked for, as a getter would, so that a
// misspelling of it gets a "did you mean".
template <class T>
[[nodiscard]] T absent(const ConfigView& view, const KeyRule& rule, T fallback) {
  view.ignore(rule.name);
  return fallback;
}
template <class T>
constexpr bool is_optional_table = false;
template <Declared T>
constexpr bool is_optional_table<std::optional<T>> = true;
template <class T>
constexpr bool is_table_array = false;
template <Declared T>
constexpr bool is_table_array<std::vector<T>> = true;
template <class T>
constexpr bool is_table_map = false;
template <class T>
constexpr bool is_table_map<std::map<std::string, T>> = true;
}  // namespace detail

// How a member type is read and shown. `fallback` is null for a required key.
template <>
struct ValueTraits<bool> {
  static std::string type(const KeyRule&) { return "bool"; }
  static std::string text(bool v) { return v ? "true" : "false"; }
  static Result<bool> read(const ConfigView& v, const KeyRule& r, const bool* fallback) {
    return fallback ? v.get_bool(r.name, *fallback) : v.get_bool(r.name);
  }
};
template <>
struct ValueTraits<std::int64_t> {
  static std::string type(const KeyRule&) { return "int"; }
  static std::string text(std::int64_t v) { return std::to_string(v); }
  static Result<std::int64_t> read(const ConfigView& v, const KeyRule& r,
                                   const std::int64_t* fallback) {
    return fallback ? v.get_int(r.name, *fallback, r.bounds) : v.get_int(r.name, r.bounds);
  }
};
template <>
struct ValueTraits<int> {
  static std::string type(const KeyRule&) { return "int"; }
  static std::string text(int v) { return std::to_string(v); }
  static Result<int> read(const ConfigView& v, const KeyRule& r, const int* fallback) {
    auto value = fallback ? v.get_int(r.name, *fallback, r.bounds) : v.get_int(r.name, r.bounds);
    if (!value) return std::unexpected(std::move(value.error()));
    return static_cast<int>(*value);
  }
};
template <>
struct ValueTraits<double> {
  static std::string type(const KeyRule&) { return "float"; }
  static std::string text(double v) { return detail::toml_number(v); }
  static Result<double> read(const ConfigView& v, const KeyRule& r, const double* fallback) {
    return fallback ? v.get_double(r.name, *fallback, r.bounds) : v.get_double(r.name, r.bounds);
  }
};
template <>
struct ValueTraits<std::string> {
  static std::string type(const KeyRule& r);
  static std::string text(const std::string& v) { return detail::toml_string(v); }
  static Result<std::string> read(const ConfigView& v, const KeyRule& r,
                                  const std::string* fallback);
};
template <>
struct ValueTraits<std::filesystem::path> {
  static std::string type(const KeyRule&) { return "path"; }
  static std::string text(const std::filesystem::path& v) {
    return detail::toml_string(v.string());
  }
  static Result<std::filesystem::path> read(const ConfigView& v, const KeyRule& r,
                                            const std::filesystem::path* fallback) {
    if (fallback && !v.has(r.name)) return detail::absent(v, r, *fallback);
    return v.get_existing_path(r.name);
  }
};
template <class T>
requires(std::is_same_v<T, double> || std::is_same_v<T, std::int64_t> ||
         std::is_same_v<T, std::string> ||
         std::is_same_v<T, bool>) struct ValueTraits<std::vector<T>> {
  static std::string type(const KeyRule& r) {
    return detail::array_type(ValueTraits<T>::type(KeyRule{}), r);
  }
  static std::string text(const std::vector<T>& v) { return detail::toml_array(v); }
  static Result<std::vector<T>> read(const ConfigView& v, const KeyRule& r,
                                     const std::vector<T>* fallback) {
    if (fallback && !v.has(r.name)) return detail::absent(v, r, *fallback);
    Result<std::vector<T>> values = [&]() -> Result<std::vector<T>> {
      if constexpr (std::is_same_v<T, double>) {
        return v.get_doubles(r.name, r.bounds);
      } else if constexpr (std::is_same_v<T, std::int64_t>) {
        return v.get_ints(r.name, r.bounds);
      } else if constexpr (std::is_same_v<T, std::string>) {
        return v.get_strings(r.name);
      } else {
        return v.get_bools(r.name);
      }
    }();
    if (!values) return values;
    if (Status ok = r.check_size(v, values->size()); !ok) {
      return std::unexpected(std::move(ok.error()));
    }
    return values;
  }
};
// A vector of doubles; a fixed size N is its size rule (and 1 value too, with .broadcast()).
template <int N>
struct ValueTraits<Eigen::Matrix<double, N, 1>> {
  using Vector = Eigen::Matrix<double, N, 1>;
  static std::string type(const KeyRule& r) {
    KeyRule sized = r;
    if (N != Eigen::Dynamic && sized.sizes.empty()) sized.sizes = allowed(r);
    return detail::array_type("float", sized);
  }
  static std::string text(const Vector& v) {
    return detail::toml_array(std::vector<double>(v.data(), v.data() + v.size()));
  }
  static Result<Vector> read(const ConfigView& v, const KeyRule& r, const Vector* fallback) {
    if (fallback && !v.has(r.name)) return detail::absent(v, r, *fallback);
    KeyRule sized = r;
    if (N != Eigen::Dynamic && sized.sizes.empty()) sized.sizes = allowed(r);
    auto values = ValueTraits<std::vector<double>>::read(v, sized, nullptr);
    if (!values) return std::unexpected(std::move(values.error()));
    Vector out;
    if (N != Eigen::Dynamic && values->size() == 1) {
      out.setConstant((*values)[0]);
    } else {
      out = Eigen::Map<const Eigen::VectorXd>(values->data(), std::ssize(*values));
    }
    if (r.normalized) {
      if (out.norm() < 1e-9) return std::unexpected(v.error(r.name, "must not be zero"));
      out.normalize();
    }
    return out;
  }
  static std::vector<int> allowed(const KeyRule& r) {
    if (r.broadcast) return {1, N};
    return {N};
  }
};
template <class T>
struct ValueTraits<std::optional<T>> {
  static std::string type(const KeyRule& r) { return ValueTraits<T>::type(r); }
  static std::string text(const std::optional<T>& v) {
    return v ? ValueTraits<T>::text(*v) : std::string();
  }
  static Result<std::optional<T>> read(const ConfigView& v, const KeyRule& r,
                                       const std::optional<T>* fallback) {
    if (!v.has(r.name)) return detail::absent(v, r, fallback ? *fallback : std::optional<T>());
    auto value = ValueTraits<T>::read(v, r, nullptr);
    if (!value) return std::unexpected(std::move(value.error()));
    return std::optional<T>(std::move(*value));
  }
};

template <class P>
class Declaration;
template <detail::Declared P>
[[nodiscard]] Result<P> parse(const ConfigView& view);
template <detail::Declared P>
[[nodiscard]] KeyList keys();

// One declared key; the setters describe it (they return the field, to chain).
template <class P>
class Field {
 public:
  Field& bounds(Bounds b) {
    rule_.bounds = b;
    rule_.has_bounds = true;
    return *this;
  }
  Field& unit(std::string text) {
    info_.unit = std::move(text);
    return *this;
  }
  Field& doc(std::string text) {
    info_.doc = std::move(text);
    return *this;
  }
  // No default: a missing key is an error.
  Field& required() {
    rule_.required = true;
    return *this;
  }
  // The array sizes the key accepts ("needs 1 or 3 values, got 2" otherwise).
  Field& sizes(std::vector<int> allowed) {
    rule_.sizes = std::move(allowed);
    return *this;
  }
  // A fixed-size vector also accepts one value, which fills every entry (one gain for all axes).
  Field& broadcast() {
    rule_.broadcast = true;
    return *this;
  }
  // A direction: a zero vector is an error, another is divided by its norm.
  Field& normalized() {
    rule_.normalized = true;
    return *this;
  }
  Field& choices(std::vector<std::string> allowed) {
    rule_.choices = std::move(allowed);
    return *this;
  }

 private:
  friend class Declaration<P>;
  KeyRule rule_;
  KeyInfo info_;
  std::function<Status(const ConfigView&, const KeyRule&, P&)> read_;
  std::function<void(const KeyRule&, const P&, KeyInfo&)> describe_;
  std::function<KeyList(const KeyRule&, const KeyInfo&)> sub_keys_;  // a sub-table's keys
  bool embedded_ = false;  // sub_keys_ are this table's own (embed())
};

template <class P>
class Declaration {
 public:
  using Check = std::function<Status(const ConfigView&, P&)>;

  // Binds `name` to `member`; its default is the member's value in P{} (unless required()).
  template <class T>
  Field<P>& key(std::string name, T P::*member) {
    Field<P>& f = fields_.emplace_back();
    f.rule_.name = name;
    f.info_.key = std::move(name);
    if constexpr (detail::Declared<T>) {
      bind_table<T>(f, member, false);
    } else if constexpr (detail::is_optional_table<T>) {
      bind_table<typename T::value_type>(f, member, true);
    } else if constexpr (detail::is_table_array<T>) {
      bind_table_array<typename T::value_type>(f, member);
    } else if constexpr (detail::is_table_map<T>) {
      bind_table_map<typename T::mapped_type>(f, member);
    } else {
      f.read_ = [member](const ConfigView& view, const KeyRule& rule, P& p) -> Status {
        const T fallback = p.*member;
        auto value = ValueTraits<T>::read(view, rule, rule.required ? nullptr : &fallback);
        if (!value) return std::unexpected(std::move(value.error()));
        p.*member = std::move(*value);
        return {};
      };
      f.describe_ = [member](const KeyRule& rule, const P& defaults, KeyInfo& info) {
        info.type = ValueTraits<T>::type(rule);
        if (!rule.required) info.default_value = ValueTraits<T>::text(defaults.*member);
      };
    }
    return f;
  }

  // The keys of S, declared once for several tables, read from this same table into `member`.
  template <detail::Declared S>
  void embed(S P::*member) {
    Field<P>& f = fields_.emplace_back();
    f.read_ = [member](const ConfigView& view, const KeyRule&, P& p) -> Status {
      auto value = ffmpc::parse<S>(view);
      if (!value) return std::unexpected(std::move(value.error()));
      p.*member = std::move(*value);
      return {};
    };
    f.sub_keys_ = [](const KeyRule&, const KeyInfo&) { return ffmpc::keys<S>(); };
    f.embedded_ = true;
  }

  // A check across keys (or a conversion) run after every key was read, in declaration order;
  // it reports with view.error(key, ...).
  void check(Check f) { checks_.push_back(std::move(f)); }

  // The table's values over P{}'s defaults; the first error stops the parse.
  [[nodiscard]] Result<P> parse(const ConfigView& view) const {
    P p{};
    for (const Field<P>& f : fields_) {
      if (Status ok = f.read_(view, f.rule_, p); !ok) return std::unexpected(std::move(ok.error()));
    }
    for (const Check& c : checks_) {
      if (Status ok = c(view, p); !ok) return std::unexpected(std::move(ok.error()));
    }
    return p;
  }

  [[nodiscard]] KeyList keys() const {
    const P defaults{};
    KeyList out;
    for (const Field<P>& f : fields_) {
      if (f.embedded_) {
        for (KeyInfo k : f.sub_keys_(f.rule_, f.info_)) out.push_back(std::move(k));
        continue;
      }
      KeyInfo info = f.info_;
      info.required = f.rule_.required;
      if (f.rule_.has_bounds) info.bounds = f.rule_.bounds.describe();
      if (f.rule_.normalized) info.bounds = "not zero; normalised";
      if (f.describe_) f.describe_(f.rule_, defaults, info);
      out.push_back(info);
      if (!f.sub_keys_) continue;
      for (KeyInfo sub : f.sub_keys_(f.rule_, info)) {
        const std::string_view joint = info.type == "table array"      ? "[]."
                                       : info.type == "tables by name" ? ".<name>."
                                                                       : ".";
        sub.key = info.key + std::string(joint) + sub.key;
        out.push_back(std::move(sub));
      }
    }
    return out;
  }

 private:
  template <class S, class M>
  void bind_table(Field<P>& f, M P::*member, bool optional);
  template <class S>
  void bind_table_array(Field<P>& f, std::vector<S> P::*member);
  template <class S>
  void bind_table_map(Field<P>& f, std::map<std::string, S> P::*member);

  std::deque<Field<P>> fields_;  // a deque: key() hands out references that stay valid
  std::vector<Check> checks_;
};

// P's declaration, built once from P::declare.
template <detail::Declared P>
[[nodiscard]] const Declaration<P>& declaration() {
  static const Declaration<P> d = [] {
    Declaration<P> out;
    P::declare(out);
    return out;
  }();
  return d;
}

template <detail::Declared P>
[[nodiscard]] Result<P> parse(const ConfigView& view) {
  return declaration<P>().parse(view);
}

template <detail::Declared P>
[[nodiscard]] KeyList keys() {
  return declaration<P>().keys();
}

template <class P>
template <class S, class M>
void Declaration<P>::bind_table(Field<P>& f, M P::*member, bool optional) {
  f.read_ = [member, optional](const ConfigView& view, const KeyRule& rule, P& p) -> Status {
    if (optional || !rule.required) {
      auto sub = view.optional_table(rule.name);
      if (!sub) return std::unexpected(std::move(sub.error()));
      if (!*sub) return {};
      auto value = ffmpc::parse<S>(**sub);
      if (!value) return std::unexpected(std::move(value.error()));
      p.*member = std::move(*value);
      return {};
    }
    auto sub = view.table(rule.name);
    if (!sub) return std::unexpected(std::move(sub.error()));
    auto value = ffmpc::parse<S>(*sub);
    if (!value) return std::unexpected(std::move(value.error()));
    p.*member = std::move(*value);
    return {};
  };
  f.describe_ = [](const KeyRule&, const P&, KeyInfo& info) { info.type = "table"; };
  f.sub_keys_ = [](const KeyRule&, const KeyInfo&) { return ffmpc::keys<S>(); };
}

template <class P>
template <class S>
void Declaration<P>::bind_table_array(Field<P>& f, std::vector<S> P::*member) {
  f.read_ = [member](const ConfigView& view, const KeyRule& rule, P& p) -> Status {
    auto tables = view.tables(rule.name);
    if (!tables) return std::unexpected(std::move(tables.error()));
    if (rule.required && tables->empty()) {
      return std::unexpected(view.error(rule.name, "needs at least one [[" + rule.name + "]]"));
    }
    std::vector<S> values;
    for (const ConfigView& t : *tables) {
      auto value = ffmpc::parse<S>(t);
      if (!value) return std::unexpected(std::move(value.error()));
      values.push_back(std::move(*value));
    }
    p.*member = std::move(values);
    return {};
  };
  f.describe_ = [](const KeyRule&, const P&, KeyInfo& info) { info.type = "table array"; };
  f.sub_keys_ = [](const KeyRule&, const KeyInfo&) { return ffmpc::keys<S>(); };
}

template <class P>
template <class S>
void Declaration<P>::bind_table_map(Field<P>& f, std::map<std::string, S> P::*member) {
  f.read_ = [member](const ConfigView& view, const KeyRule& rule, P& p) -> Status {
    auto table = view.optional_table(rule.name);
    if (!table) return std::unexpected(std::move(table.error()));
    if (!*table) return {};
    std::map<std::string, S> values;
    for (const std::string& name : (*table)->keys()) {
      Result<S> value = [&]() -> Result<S> {
        if constexpr (detail::Declared<S>) {
          auto sub = (*table)->table(name);
          if (!sub) return std::unexpected(std::move(sub.error()));
          return ffmpc::parse<S>(*sub);
        } else {
          KeyRule entry = rule;
          entry.name = name;
          return ValueTraits<S>::read(**table, entry, nullptr);
        }
      }();
      if (!value) return std::unexpected(std::move(value.error()));
      values.emplace(name, std::move(*value));
    }
    p.*member = std::move(values);
    return {};
  };
  if constexpr (detail::Declared<S>) {
    f.describe_ = [](const KeyRule&, const P&, KeyInfo& info) { info.type = "tables by name"; };
    f.sub_keys_ = [](const KeyRule&, const KeyInfo&) { return ffmpc::keys<S>(); };
  } else {
    // The entries' row, `key.<name>`: S's type, the field's bounds and unit.
    f.describe_ = [](const KeyRule&, const P&, KeyInfo& info) { info.type = "table"; };
    f.sub_keys_ = [](const KeyRule& rule, const KeyInfo& table) {
      KeyInfo entry{"<name>", ValueTraits<S>::type(rule), "", false, table.bounds, table.unit,
                    table.doc};
      return KeyList{std::move(entry)};
    };
  }
}

// The keys as a Markdown table (key, type, default, bounds, unit, doc), one row per key.
[[nodiscard]] std::string markdown_table(const KeyList& keys);

}  // namespace ffmpc
