#pragma once
// TOML configuration: a Config owns one parsed file (plus its `--set` overrides); a ConfigView is a
// table inside it, at a key path, with typed accessors that return Result. Every error carries the
// file position and the key path. A view records which keys were asked for, so that after the
// whole config was read, Config::check_unknown_keys() reports every key nobody read (typos
// included, with a "did you mean"). Integers are accepted where floats are expected.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ffmpc/core/error.hpp"

namespace ffmpc {

namespace detail {
struct ConfigDocument;
struct ConfigTable;
}  // namespace detail

// Where a key or value was written: a file position, or the `--set ...` argument it came from
// (then line and column are 0).
struct SourcePosition {
  std::string file;
  int line = 0;
  int column = 0;
};

// Accepted range of a number; `must_be` describes it in an error ("must be positive"). A range
// with any bound holds finite numbers only (inf passes no bound; an unbounded key accepts it),
// unless `infinity_allowed` says that inf means something for the key (a cutoff of inf: no filter).
struct Bounds {
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive = false;
  bool max_exclusive = false;
  bool infinity_allowed = false;

  [[nodiscard]] bool contains(double value) const;
  [[nodiscard]] std::string describe() const;  // "positive", "in [0, 1]", ">= 2", ...
};
[[nodiscard]] Bounds positive();                  // > 0
[[nodiscard]] Bounds non_negative();              // >= 0
[[nodiscard]] Bounds at_least(double min);        // >= min
[[nodiscard]] Bounds at_most(double max);         // <= max
[[nodiscard]] Bounds in(double min, double max);  // [min, max]

class ConfigView;

class Config {
 public:
  // Parses `file`; a syntax error is an Error of kind parse at its position.
  [[nodiscard]] static Result<Config> load(const std::filesystem::path& file);
  // Parses `text` as if read from `source_name` (tests, generated configs).
  [[nodiscard]] static Result<Config> parse(std::string_view text, std::string source_name);

  // `key.path=<TOML value>`, e.g. `controller.horizon=10`, `study.seeds=[1,2]`,
  // `robot.urdf=robots/x.urdf` (a value that is not valid TOML is taken as a string). Creates the
  // key when missing: a key that nothing reads later is reported by check_unknown_keys(), with the
  // `--set` argument as its position. Path segments that are integers index arrays of tables
  // (`cost.0.weight=2`); the index one past the last entry appends one (`cost.9={type = ...}`
  // or `cost.9.type="..."` on a config with nine [[cost]] tables).
  [[nodiscard]] Status apply_override(std::string_view assignment);
  [[nodiscard]] Status apply_overrides(std::span<const std::string> assignments);

  [[nodiscard]] ConfigView root() const;
  // The path given to load() (or the source name given to parse()).
  [[nodiscard]] const std::filesystem::path& file() const;

  // Every key present in a table that was opened as a view but never read, as errors
  // `file:line:col: error: unknown key 'horizonn' in [controller]; did you mean 'horizon'?`,
  // in file order. A sub-table nobody opened counts as one unknown key.
  [[nodiscard]] std::vector<Error> unknown_keys() const;
  // The first of unknown_keys() (with a note counting the others), or success.
  [[nodiscard]] Status check_unknown_keys() const;

  // The config as TOML text, overrides applied (to save next to a run's results).
  [[nodiscard]] std::string to_toml() const;

 private:
  explicit Config(std::shared_ptr<detail::ConfigDocument> doc) : doc_(std::move(doc)) {}
  std::shared_ptr<detail::ConfigDocument> doc_;
};

// A table of a Config. Cheap to copy; copies share the record of read keys. Valid as long as any
// Config or view of the same document lives.
class ConfigView {
 public:
  // Key path of this table: "" for the root, "controller.contact", "cost[1]".
  [[nodiscard]] const std::string& path() const;
  // "[controller]", "[[cost]] #2", "the top level": how messages name this table.
  [[nodiscard]] std::string display_name() const;
  [[nodiscard]] const std::filesystem::path& file() const;
  // Directory of the config file: relative paths inside the config are relative to it.
  [[nodiscard]] std::filesystem::path directory() const;
  // Dotted path of a key of this table: "controller.horizon".
  [[nodiscard]] std::string key_path(std::string_view key) const;

  // Presence tests do not count as reading a key.
  [[nodiscard]] bool has(std::string_view key) const;
  // All keys of this table, sorted by name (for map-like tables such as `lock = { A7 = 0.0 }`).
  [[nodiscard]] std::vector<std::string> keys() const;

  // Required getters fail when the key is missing; the overloads with a fallback return it when
  // the key is missing (but still fail on a wrong type or range).
  [[nodiscard]] Result<bool> get_bool(std::string_view key) const;
  [[nodiscard]] Result<bool> get_bool(std::string_view key, bool fallback) const;
  [[nodiscard]] Result<std::int64_t> get_int(std::string_view key, const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::int64_t> get_int(std::string_view key, std::int64_t fallback,
                                             const Bounds& bounds = {}) const;
  [[nodiscard]] Result<double> get_double(std::string_view key, const Bounds& bounds = {}) const;
  [[nodiscard]] Result<double> get_double(std::string_view key, double fallback,
                                          const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::string> get_string(std::string_view key) const;
  [[nodiscard]] Result<std::string> get_string(std::string_view key, std::string fallback) const;
  // A string that must be one of `choices` ("did you mean" otherwise).
  [[nodiscard]] Result<std::string> get_choice(std::string_view key,
                                               std::span<const std::string_view> choices) const;
  [[nodiscard]] Result<std::string> get_choice(std::string_view key,
                                               std::span<const std::string_view> choices,
                                               std::string fallback) const;
  // A file path: absolute, or relative to the config's directory, else to the working directory;
  // the file must exist and be a regular file (not a device, a pipe or a folder).
  [[nodiscard]] Result<std::filesystem::path> get_existing_path(std::string_view key) const;

  [[nodiscard]] Result<std::vector<double>> get_doubles(std::string_view key,
                                                        const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::vector<double>> get_doubles(std::string_view key,
                                                        std::vector<double> fallback,
                                                        const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::vector<std::int64_t>> get_ints(std::string_view key,
                                                           const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::vector<std::int64_t>> get_ints(std::string_view key,
                                                           std::vector<std::int64_t> fallback,
                                                           const Bounds& bounds = {}) const;
  [[nodiscard]] Result<std::vector<bool>> get_bools(std::string_view key) const;
  [[nodiscard]] Result<std::vector<std::string>> get_strings(std::string_view key) const;
  [[nodiscard]] Result<std::vector<std::string>> get_strings(
      std::string_view key, std::vector<std::string> fallback) const;
  // Each element of the array `key` as TOML text (`10`, `[300.0]`, `"per_node"`), to be applied
  // as `--set`-style assignments (a study's sweep values); tables are refused.
  [[nodiscard]] Result<std::vector<std::string>> get_value_texts(std::string_view key) const;

  // Sub-table `[this.key]` (or an inline table `key = { ... }`).
  [[nodiscard]] Result<ConfigView> table(std::string_view key) const;
  [[nodiscard]] Result<std::optional<ConfigView>> optional_table(std::string_view key) const;
  // Array of tables `[[this.key]]`; empty when the key is missing.
  [[nodiscard]] Result<std::vector<ConfigView>> tables(std::string_view key) const;

  // Marks `key` as read without reading it (a section handled elsewhere); also makes it a
  // "did you mean" candidate.
  void ignore(std::string_view key) const;
  // Unknown keys of this table only (see Config::check_unknown_keys for the whole document).
  [[nodiscard]] Status finish() const;

  // Position of a key (of its value when present), else of this table.
  [[nodiscard]] SourcePosition position(std::string_view key) const;
  [[nodiscard]] SourcePosition position() const;
  // An error at `key`'s position with its key path, for checks the getters cannot express:
  // `return std::unexpected(view.error("stiffness", "needs 1 or 3 values"));` prints
  // `file:l:c: error: 'controller.contact.stiffness' needs 1 or 3 values`.
  [[nodiscard]] Error error(std::string_view key, std::string_view message,
                            ErrorKind kind = ErrorKind::config) const;
  // Attaches `key`'s position and path to an error from elsewhere (e.g. a Registry lookup).
  [[nodiscard]] Error locate(Error error, std::string_view key) const;

 private:
  friend class Config;
  ConfigView(std::shared_ptr<detail::ConfigDocument> doc, detail::ConfigTable* table)
      : doc_(std::move(doc)), table_(table) {}
  std::shared_ptr<detail::ConfigDocument> doc_;
  detail::ConfigTable* table_;  // owned by doc_
};

}  // namespace ffmpc
