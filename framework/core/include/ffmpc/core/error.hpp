#pragma once
// Errors and Result<T>: every boundary that meets input (files, config, plugins, network) returns
// a Result. An Error prints like a compiler diagnostic: `file:line:col: error: message`.

#include <expected>
#include <string>
#include <string_view>
#include <vector>

namespace ffmpc {

enum class ErrorKind {
  invalid_argument,  // bad value given by a caller or a user (exit code 2)
  not_found,         // file, frame, plugin, key that does not exist (exit code 2)
  parse,             // malformed file (exit code 2)
  config,            // config that parses but is wrong (exit code 2)
  plugin,            // plugin that cannot be loaded or registered (exit code 2)
  io,                // reading or writing failed at run time (exit code 1)
  transport,         // DDS failure (exit code 1)
  runtime,           // anything else that fails while running (exit code 1)
};

[[nodiscard]] std::string_view to_string(ErrorKind kind);

// Where an error comes from; each field is optional (empty / 0 = unknown).
struct ErrorContext {
  std::string file;
  int line = 0;
  int column = 0;
  std::string key_path;  // e.g. "controller.horizon"
  std::string note;      // free text, e.g. "while loading plugin 'classical'"
};

class Error {
 public:
  Error(ErrorKind kind, std::string message) : kind_(kind), message_(std::move(message)) {}

  [[nodiscard]] ErrorKind kind() const { return kind_; }
  [[nodiscard]] const std::string& message() const { return message_; }
  // Innermost first: the first entry is where the error happened, later entries say what the
  // program was doing (the "while ..." chain).
  [[nodiscard]] const std::vector<ErrorContext>& context() const { return context_; }

  Error& at(std::string file, int line = 0, int column = 0) &;
  Error&& at(std::string file, int line = 0, int column = 0) &&;
  Error& key(std::string key_path) &;
  Error&& key(std::string key_path) &&;
  Error& note(std::string text) &;
  Error&& note(std::string text) &&;

  // True for errors caused by bad input (exit code 2), false for run-time failures (exit code 1).
  [[nodiscard]] bool is_input_error() const;
  [[nodiscard]] int exit_code() const { return is_input_error() ? 2 : 1; }

  // `file:line:col: error: message` then one `note:` line per further context entry.
  [[nodiscard]] std::string to_string() const;

 private:
  ErrorKind kind_;
  std::string message_;
  std::vector<ErrorContext> context_;
};

template <class T>
using Result = std::expected<T, Error>;

using Status = Result<void>;

[[nodiscard]] inline std::unexpected<Error> fail(ErrorKind kind, std::string message) {
  return std::unexpected<Error>(Error(kind, std::move(message)));
}

// Closest candidates to `name` among `candidates` by edit distance, for "did you mean" hints.
[[nodiscard]] std::vector<std::string> closest_names(std::string_view name,
                                                     const std::vector<std::string>& candidates,
                                                     std::size_t max_results = 3);
// "; did you mean 'x'?" or "; did you mean one of 'x', 'y'?" or "" when nothing is close.
[[nodiscard]] std::string did_you_mean(std::string_view name,
                                       const std::vector<std::string>& candidates);

}  // namespace ffmpc
