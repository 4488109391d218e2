#include "ffmpc/core/config.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

namespace ffmpc {

namespace detail {

// Read-tracking record of one TOML table that was opened as a view.
struct ConfigTable {
  toml::table* node = nullptr;
  std::string path;     // "controller.contact", "cost[1]", "" for the root
  std::string display;  // "[controller.contact]", "[[cost]] #2", "the top level"
  std::set<std::string, std::less<>> queried;
};

struct ConfigDocument {
  std::filesystem::path file;
  toml::table root;
  std::map<const toml::table*, std::unique_ptr<ConfigTable>> tables;

  ConfigTable* open(toml::table* node, std::string path, std::string display) {
    auto [it, inserted] = tables.try_emplace(node);
    if (inserted) {
      it->second = std::make_unique<ConfigTable>();
      it->second->node = node;
      it->second->path = std::move(path);
      it->second->display = std::move(display);
    }
    return it->second.get();
  }
};

}  // namespace detail

namespace {

constexpr std::string_view set_prefix = "--set ";

SourcePosition to_position(const toml::source_region& region, const std::filesystem::path& file) {
  SourcePosition p;
  p.file = region.path ? *region.path : file.string();
  // A value given on the command line has no useful line/column: the argument names it.
  if (!p.file.starts_with(set_prefix)) {
    p.line = static_cast<int>(region.begin.line);
    p.column = static_cast<int>(region.begin.column);
  }
  return p;
}

Error at(Error e, const SourcePosition& p) {
  return std::move(e).at(p.file, p.line, p.column);
}

std::string_view type_name(toml::node_type type) {
  switch (type) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a floating-point number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

std::string format_number(double x) {
  return fmt::format("{}", x);
}

Result<toml::table> parse_toml(std::string_view text, std::string source_name) {
  try {
    return toml::parse(text, std::move(source_name));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    return std::unexpected(Error(ErrorKind::parse, std::string(e.description()))
                               .at(src.path ? *src.path : std::string{},
                                   static_cast<int>(src.begin.line),
                                   static_cast<int>(src.begin.column)));
  }
}

// TOML basic string with the characters that need escaping escaped.
std::string toml_quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::optional<std::size_t> parse_index(std::string_view s) {
  std::size_t value = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (ec != std::errc{} || ptr != s.data() + s.size()) return std::nullopt;
  return value;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Bounds

bool Bounds::contains(double value) const {
  if (std::isnan(value)) return !min && !max;
  // A bounded key takes a finite number: "positive" means (0, inf), not inf itself.
  if (std::isinf(value) && (min || max) && !infinity_allowed) return false;
  if (min && (min_exclusive ? value <= *min : value < *min)) return false;
  if (max && (max_exclusive ? value >= *max : value > *max)) return false;
  return true;
}

std::string Bounds::describe() const {
  if (min && *min == 0.0 && !max) return min_exclusive ? "positive" : "non-negative";
  if (min && max) {
    return fmt::format("in {}{}, {}{}", min_exclusive ? "(" : "[", format_number(*min),
                       format_number(*max), max_exclusive ? ")" : "]");
  }
  if (min) return fmt::format("{} {}", min_exclusive ? ">" : ">=", format_number(*min));
  if (max) return fmt::format("{} {}", max_exclusive ? "<" : "<=", format_number(*max));
  return "any number";
}

Bounds positive() {
  return Bounds{0.0, std::nullopt, true, false, false};
}
Bounds non_negative() {
  return Bounds{0.0, std::nullopt, false, false, false};
}
Bounds at_least(double min) {
  return Bounds{min, std::nullopt, false, false, false};
}
Bounds at_most(double max) {
  return Bounds{std::nullopt, max, false, false, false};
}
Bounds in(double min, double max) {
  return Bounds{min, max, false, false, false};
}

// ---------------------------------------------------------------------------------------------
// Config

Result<Config> Config::load(const std::filesystem::path& file) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    return std::unexpected(
        Error(ErrorKind::not_found, "config file not found or not a regular file").at(file));
  }
  try {
    auto doc = std::make_shared<detail::ConfigDocument>();
    doc->file = file;
    doc->root = toml::parse_file(file.string());
    return Config(std::move(doc));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    return std::unexpected(Error(ErrorKind::parse, std::string(e.description()))
                               .at(file.string(), static_cast<int>(src.begin.line),
                                   static_cast<int>(src.begin.column)));
  }
}

Result<Config> Config::parse(std::string_view text, std::string source_name) {
  auto doc = std::make_shared<detail::ConfigDocument>();
  doc->file = source_name;
  auto root = parse_toml(text, std::move(source_name));
  if (!root) return std::unexpected(std::move(root.error()));
  doc->root = std::move(*root);
  return Config(std::move(doc));
}

Status Config::apply_override(std::string_view assignment) {
  if (!doc_->tables.empty()) {
    return fail(ErrorKind::runtime, "overrides must be applied before the config is read");
  }
  const std::string source = std::string(set_prefix) + std::string(assignment);
  const std::size_t eq = assignment.find('=');
  if (eq == std::string_view::npos) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("--set expects key.path=value, got '{}'", assignment));
  }
  // `key.path=value` is itself a TOML document; a value that is not TOML is taken as a string.
  auto snippet = parse_toml(assignment, source);
  if (!snippet) {
    snippet = parse_toml(
        std::string(assignment.substr(0, eq + 1)) + toml_quote(assignment.substr(eq + 1)), source);
  }
  if (!snippet) {
    return fail(ErrorKind::invalid_argument,
                fmt::format("cannot parse '--set {}': {}", assignment, snippet.error().message()));
  }

  // The snippet is a chain of one-key tables down to the value.
  std::vector<const toml::key*> keys;
  toml::table* level = &*snippet;
  toml::node* leaf = nullptr;
  while (leaf == nullptr) {
    if (level->size() != 1) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("'--set {}' must set exactly one key", assignment));
    }
    auto it = level->begin();
    keys.push_back(&it->first);
    toml::table* sub = it->second.as_table();
    if (sub != nullptr && !sub->is_inline()) {
      level = sub;
    } else {
      leaf = &it->second;
    }
  }

  std::string walked;
  toml::node* cursor = &doc_->root;
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    const std::string seg(keys[i]->str());
    walked += (walked.empty() ? "" : ".") + seg;
    if (toml::table* t = cursor->as_table()) {
      toml::node* child = t->get(seg);
      if (child == nullptr) child = &t->insert(*keys[i], toml::table{}).first->second;
      cursor = child;
    } else if (toml::array* a = cursor->as_array()) {
      const auto index = parse_index(seg);
      // The index one past the end appends a table (`--set cost.9.type=...` adds a tenth term).
      if (index && *index == a->size()) a->push_back(toml::table{});
      if (!index || *index >= a->size()) {
        return fail(ErrorKind::invalid_argument,
                    fmt::format("'--set {}': '{}' has {} entries, '{}' is not one of them (the "
                                "index {} appends one)",
                                assignment, walked.substr(0, walked.size() - seg.size() - 1),
                                a->size(), seg, a->size()));
      }
      cursor = a->get(*index);
    }
    if (!cursor->is_table() && !cursor->is_array()) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("'--set {}': '{}' is {}, not a table", assignment, walked,
                              type_name(cursor->type())));
    }
  }

  const toml::key& last = *keys.back();
  Status status;
  leaf->visit([&](auto&& value) {
    if (toml::table* t = cursor->as_table()) {
      t->insert_or_assign(last, std::move(value));
    } else if (toml::array* a = cursor->as_array()) {
      const auto index = parse_index(last.str());
      if (index && *index == a->size()) {
        a->push_back(std::move(value));  // one past the end appends
        return;
      }
      if (!index || *index >= a->size()) {
        status = fail(ErrorKind::invalid_argument,
                      fmt::format("'--set {}': '{}' has {} entries, '{}' is not one of them (the "
                                  "index {} appends one)",
                                  assignment, walked, a->size(), last.str(), a->size()));
        return;
      }
      a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(*index), std::move(value));
    }
  });
  return status;
}

Status Config::apply_overrides(std::span<const std::string> assignments) {
  for (const std::string& a : assignments) {
    if (auto s = apply_override(a); !s) return s;
  }
  return {};
}

ConfigView Config::root() const {
  return ConfigView(doc_, doc_->open(&doc_->root, "", "the top level"));
}

const std::filesystem::path& Config::file() const {
  return doc_->file;
}

std::vector<Error> Config::unknown_keys() const {
  struct Found {
    SourcePosition position;
    Error error;
  };
  std::vector<Found> found;
  for (const auto& [node, table] : doc_->tables) {
    std::vector<std::string> candidates(table->queried.begin(), table->queried.end());
    for (const auto& [key, value] : *table->node) {
      if (table->queried.contains(key.str())) continue;
      SourcePosition p = to_position(key.source(), doc_->file);
      std::string message = fmt::format("unknown key '{}' in {}{}", key.str(), table->display,
                                        did_you_mean(key.str(), candidates));
      found.push_back({p, at(Error(ErrorKind::config, std::move(message)), p)});
    }
  }
  // File order; keys given with --set (no line) after the file's.
  std::stable_sort(found.begin(), found.end(), [](const Found& a, const Found& b) {
    const bool a_set = a.position.line == 0;
    const bool b_set = b.position.line == 0;
    if (a_set != b_set) return b_set;
    return std::tie(a.position.line, a.position.column, a.position.file) <
           std::tie(b.position.line, b.position.column, b.position.file);
  });
  std::vector<Error> out;
  out.reserve(found.size());
  for (Found& f : found) out.push_back(std::move(f.error));
  return out;
}

Status Config::check_unknown_keys() const {
  std::vector<Error> errors = unknown_keys();
  if (errors.empty()) return {};
  Error first = std::move(errors.front());
  if (errors.size() > 1) {
    first.note(fmt::format("{} more unknown key{} in this config", errors.size() - 1,
                           errors.size() > 2 ? "s" : ""));
  }
  return std::unexpected(std::move(first));
}

std::string Config::to_toml() const {
  std::ostringstream out;
  out << toml::toml_formatter(doc_->root);
  return out.str();
}

// ---------------------------------------------------------------------------------------------
// ConfigView

namespace {

// The node at `key` of `table`, marking the key as asked for.
toml::node* lookup(detail::ConfigTable& table, std::string_view key) {
  if (!table.queried.contains(key)) table.queried.emplace(key);
  return table.node->get(key);
}

}  // namespace

const std::string& ConfigView::path() const {
  return table_->path;
}
std::string ConfigView::display_name() const {
  return table_->display;
}
const std::filesystem::path& ConfigView::file() const {
  return doc_->file;
}
std::filesystem::path ConfigView::directory() const {
  return doc_->file.parent_path();
}
std::string ConfigView::key_path(std::string_view key) const {
  return table_->path.empty() ? std::string(key) : table_->path + "." + std::string(key);
}

bool ConfigView::has(std::string_view key) const {
  return table_->node->contains(key);
}

std::vector<std::string> ConfigView::keys() const {
  std::vector<std::string> out;
  for (const auto& [key, value] : *table_->node) out.emplace_back(key.str());
  return out;
}

SourcePosition ConfigView::position() const {
  // The root table has no header line of its own: name the file only.
  if (table_->node == &doc_->root) return SourcePosition{doc_->file.string(), 0, 0};
  return to_position(table_->node->source(), doc_->file);
}

SourcePosition ConfigView::position(std::string_view key) const {
  if (const toml::node* n = table_->node->get(key)) return to_position(n->source(), doc_->file);
  return position();
}

Error ConfigView::error(std::string_view key, std::string_view message, ErrorKind kind) const {
  return at(Error(kind, fmt::format("'{}' {}", key_path(key), message)), position(key))
      .key(key_path(key));
}

Error ConfigView::locate(Error error, std::string_view key) const {
  return at(std::move(error), position(key)).key(key_path(key));
}

void ConfigView::ignore(std::string_view key) const {
  lookup(*table_, key);
}

Status ConfigView::finish() const {
  std::vector<std::string> candidates(table_->queried.begin(), table_->queried.end());
  for (const auto& [key, value] : *table_->node) {
    if (table_->queried.contains(key.str())) continue;
    return std::unexpected(at(
        Error(ErrorKind::config, fmt::format("unknown key '{}' in {}{}", key.str(), table_->display,
                                             did_you_mean(key.str(), candidates))),
        to_position(key.source(), doc_->file)));
  }
  return {};
}

namespace {

// Typed extraction shared by the getters. `what` names the expected type in messages.
struct Access {
  const ConfigView& view;
  std::string_view key;

  Error missing() const {
    return Error(ErrorKind::config, fmt::format("missing required key '{}' in {}",
                                                view.key_path(key), view.display_name()))
        .at(view.position().file, view.position().line, view.position().column)
        .key(view.key_path(key));
  }
  Error wrong_type(const toml::node& n, std::string_view what, std::string_view sub = {}) const {
    const std::string path = view.key_path(key) + std::string(sub);
    const SourcePosition p = to_position(n.source(), view.file());
    return at(Error(ErrorKind::config,
                    fmt::format("'{}' must be {}, got {}", path, what, type_name(n.type()))),
              p)
        .key(view.key_path(key));
  }
  Error not_a_number(const toml::node& n, std::string_view sub = {}) const {
    const std::string path = view.key_path(key) + std::string(sub);
    const SourcePosition p = to_position(n.source(), view.file());
    return at(Error(ErrorKind::config, fmt::format("'{}' must be a number, got nan", path)), p)
        .key(view.key_path(key));
  }
  Error out_of_range(const toml::node& n, double value, const Bounds& b,
                     std::string_view sub = {}) const {
    const std::string path = view.key_path(key) + std::string(sub);
    const SourcePosition p = to_position(n.source(), view.file());
    const char* finite = std::isinf(value) ? " and finite" : "";
    return at(Error(ErrorKind::config, fmt::format("'{}' must be {}{}, got {}", path, b.describe(),
                                                   finite, format_number(value))),
              p)
        .key(view.key_path(key));
  }
};

Result<bool> as_bool(const Access& a, const toml::node& n) {
  if (const auto* v = n.as_boolean()) return v->get();
  return std::unexpected(a.wrong_type(n, "a boolean"));
}

Result<std::int64_t> as_int(const Access& a, const toml::node& n, const Bounds& b,
                            std::string_view sub = {}) {
  const auto* v = n.as_integer();
  if (v == nullptr) return std::unexpected(a.wrong_type(n, "an integer", sub));
  if (!b.contains(static_cast<double>(v->get())))
    return std::unexpected(a.out_of_range(n, static_cast<double>(v->get()), b, sub));
  return v->get();
}

Result<double> as_double(const Access& a, const toml::node& n, const Bounds& b,
                         std::string_view sub = {}) {
  double x = 0.0;
  if (const auto* f = n.as_floating_point()) {
    x = f->get();
  } else if (const auto* i = n.as_integer()) {
    x = static_cast<double>(i->get());
  } else {
    return std::unexpected(a.wrong_type(n, "a number", sub));
  }
  // NaN is no value any key can mean (and passes no bound): refused everywhere.
  if (std::isnan(x)) return std::unexpected(a.not_a_number(n, sub));
  if (!b.contains(x)) return std::unexpected(a.out_of_range(n, x, b, sub));
  return x;
}

Result<std::string> as_string(const Access& a, const toml::node& n, std::string_view sub = {}) {
  if (const auto* s = n.as_string()) return s->get();
  return std::unexpected(a.wrong_type(n, "a string", sub));
}

template <class T, class F>
Result<std::vector<T>> as_vector(const Access& a, const toml::node& n, std::string_view what,
                                 F&& element) {
  const toml::array* arr = n.as_array();
  if (arr == nullptr) return std::unexpected(a.wrong_type(n, what));
  std::vector<T> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    auto v = element((*arr)[i], fmt::format("[{}]", i));
    if (!v) return std::unexpected(std::move(v.error()));
    out.push_back(std::move(*v));
  }
  return out;
}

}  // namespace

Result<bool> ConfigView::get_bool(std::string_view key) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_bool(a, *n);
}

Result<bool> ConfigView::get_bool(std::string_view key, bool fallback) const {
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return fallback;
  return as_bool(Access{*this, key}, *n);
}

Result<std::int64_t> ConfigView::get_int(std::string_view key, const Bounds& bounds) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_int(a, *n, bounds);
}

Result<std::int64_t> ConfigView::get_int(std::string_view key, std::int64_t fallback,
                                         const Bounds& bounds) const {
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return fallback;
  return as_int(Access{*this, key}, *n, bounds);
}

Result<double> ConfigView::get_double(std::string_view key, const Bounds& bounds) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_double(a, *n, bounds);
}

Result<double> ConfigView::get_double(std::string_view key, double fallback,
                                      const Bounds& bounds) const {
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return fallback;
  return as_double(Access{*this, key}, *n, bounds);
}

Result<std::string> ConfigView::get_string(std::string_view key) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_string(a, *n);
}

Result<std::string> ConfigView::get_string(std::string_view key, std::string fallback) const {
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return fallback;
  return as_string(Access{*this, key}, *n);
}

namespace {

Result<std::string> check_choice(const ConfigView& view, std::string_view key,
                                 std::span<const std::string_view> choices, std::string value) {
  if (std::find(choices.begin(), choices.end(), value) != choices.end()) return value;
  std::vector<std::string> names(choices.begin(), choices.end());
  std::string list;
  for (const std::string& c : names) list += (list.empty() ? "'" : ", '") + c + "'";
  return std::unexpected(view.error(
      key, fmt::format("must be one of {}, got '{}'{}", list, value, did_you_mean(value, names))));
}

}  // namespace

Result<std::string> ConfigView::get_choice(std::string_view key,
                                           std::span<const std::string_view> choices) const {
  auto s = get_string(key);
  if (!s) return s;
  return check_choice(*this, key, choices, std::move(*s));
}

Result<std::string> ConfigView::get_choice(std::string_view key,
                                           std::span<const std::string_view> choices,
                                           std::string fallback) const {
  auto s = get_string(key, std::move(fallback));
  if (!s) return s;
  return check_choice(*this, key, choices, std::move(*s));
}

Result<std::filesystem::path> ConfigView::get_existing_path(std::string_view key) const {
  auto s = get_string(key);
  if (!s) return std::unexpected(std::move(s.error()));
  const std::filesystem::path given(*s);
  std::error_code ec;
  // A device or a folder is refused: /dev/zero would be read until the memory runs out.
  const auto found = [&](const std::filesystem::path& p) -> Result<std::filesystem::path> {
    if (std::filesystem::is_regular_file(p, ec)) return p;
    return std::unexpected(
        error(key, fmt::format("names '{}', which is not a regular file", p.string())));
  };
  if (given.is_absolute()) {
    if (std::filesystem::exists(given, ec)) return found(given);
    return std::unexpected(error(key, fmt::format("names a file that does not exist: '{}'", *s),
                                 ErrorKind::not_found));
  }
  const std::filesystem::path beside = (directory() / given).lexically_normal();
  if (std::filesystem::exists(beside, ec)) return found(beside);
  if (std::filesystem::exists(given, ec)) return found(given);
  return std::unexpected(
      error(key,
            fmt::format("names a file that does not exist: '{}' (looked in '{}' and in the working "
                        "directory)",
                        *s, directory().empty() ? std::string(".") : directory().string()),
            ErrorKind::not_found));
}

Result<std::vector<double>> ConfigView::get_doubles(std::string_view key,
                                                    const Bounds& bounds) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_vector<double>(a, *n, "an array of numbers", [&](const toml::node& e, std::string sub) {
    return as_double(a, e, bounds, sub);
  });
}

Result<std::vector<double>> ConfigView::get_doubles(std::string_view key,
                                                    std::vector<double> fallback,
                                                    const Bounds& bounds) const {
  if (!has(key)) {
    lookup(*table_, key);
    return fallback;
  }
  return get_doubles(key, bounds);
}

Result<std::vector<std::int64_t>> ConfigView::get_ints(std::string_view key,
                                                       const Bounds& bounds) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_vector<std::int64_t>(
      a, *n, "an array of integers",
      [&](const toml::node& e, std::string sub) { return as_int(a, e, bounds, sub); });
}

Result<std::vector<std::int64_t>> ConfigView::get_ints(std::string_view key,
                                                       std::vector<std::int64_t> fallback,
                                                       const Bounds& bounds) const {
  if (!has(key)) {
    lookup(*table_, key);
    return fallback;
  }
  return get_ints(key, bounds);
}

Result<std::vector<bool>> ConfigView::get_bools(std::string_view key) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_vector<bool>(a, *n, "an array of booleans",
                         [&](const toml::node& e, std::string sub) -> Result<bool> {
                           if (const auto* b = e.as_boolean()) return b->get();
                           return std::unexpected(a.wrong_type(e, "a boolean", sub));
                         });
}

Result<std::vector<std::string>> ConfigView::get_strings(std::string_view key) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_vector<std::string>(
      a, *n, "an array of strings",
      [&](const toml::node& e, std::string sub) { return as_string(a, e, sub); });
}

Result<std::vector<std::string>> ConfigView::get_strings(std::string_view key,
                                                         std::vector<std::string> fallback) const {
  if (!has(key)) {
    lookup(*table_, key);
    return fallback;
  }
  return get_strings(key);
}

Result<std::vector<std::string>> ConfigView::get_value_texts(std::string_view key) const {
  const Access a{*this, key};
  const toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::unexpected(a.missing());
  return as_vector<std::string>(
      a, *n, "an array of values",
      [&](const toml::node& e, std::string sub) -> Result<std::string> {
        if (e.is_table()) return std::unexpected(a.wrong_type(e, "a value, not a table", sub));
        std::ostringstream text;
        e.visit([&](const auto& v) {
          if constexpr (toml::is_array<decltype(v)>) {
            text << toml::toml_formatter(v, toml::format_flags::none);
          } else {
            text << v;
          }
        });
        return std::move(text).str();
      });
}

Result<ConfigView> ConfigView::table(std::string_view key) const {
  auto t = optional_table(key);
  if (!t) return std::unexpected(std::move(t.error()));
  if (!*t) return std::unexpected(Access{*this, key}.missing());
  return **t;
}

Result<std::optional<ConfigView>> ConfigView::optional_table(std::string_view key) const {
  toml::node* n = lookup(*table_, key);
  if (n == nullptr) return std::optional<ConfigView>{};
  toml::table* t = n->as_table();
  if (t == nullptr) return std::unexpected(Access{*this, key}.wrong_type(*n, "a table"));
  const std::string path = key_path(key);
  return std::optional<ConfigView>(ConfigView(doc_, doc_->open(t, path, "[" + path + "]")));
}

Result<std::vector<ConfigView>> ConfigView::tables(std::string_view key) const {
  toml::node* n = lookup(*table_, key);
  std::vector<ConfigView> out;
  if (n == nullptr) return out;
  const Access a{*this, key};
  toml::array* arr = n->as_array();
  if (arr == nullptr) return std::unexpected(a.wrong_type(*n, "an array of tables ([[...]])"));
  const std::string path = key_path(key);
  for (std::size_t i = 0; i < arr->size(); ++i) {
    toml::table* t = arr->get(i)->as_table();
    if (t == nullptr)
      return std::unexpected(a.wrong_type(*arr->get(i), "a table", fmt::format("[{}]", i)));
    out.push_back(ConfigView(doc_, doc_->open(t, fmt::format("{}[{}]", path, i),
                                              fmt::format("[[{}]] #{}", path, i + 1))));
  }
  return out;
}

}  // namespace ffmpc
