#pragma once
// Minimal logging to stderr: `log_info("loaded {} plugins", n)`. The level comes from
// set_log_level() (the `ffmpc -v/-q` flags) or the FFMPC_LOG environment variable
// (debug|info|warning|error|off); the default is info.

#include <fmt/format.h>

#include <optional>
#include <string_view>

namespace ffmpc {

enum class LogLevel { debug, info, warning, error, off };

void set_log_level(LogLevel level);
[[nodiscard]] LogLevel log_level();
[[nodiscard]] std::optional<LogLevel> parse_log_level(std::string_view name);

namespace detail {
void write_log(LogLevel level, std::string_view message);
}

template <class... Args>
void log_message(LogLevel level, fmt::format_string<Args...> format, Args&&... args) {
  if (level < log_level()) return;
  detail::write_log(level, fmt::format(format, std::forward<Args>(args)...));
}
template <class... Args>
void log_debug(fmt::format_string<Args...> format, Args&&... args) {
  log_message(LogLevel::debug, format, std::forward<Args>(args)...);
}
template <class... Args>
void log_info(fmt::format_string<Args...> format, Args&&... args) {
  log_message(LogLevel::info, format, std::forward<Args>(args)...);
}
template <class... Args>
void log_warning(fmt::format_string<Args...> format, Args&&... args) {
  log_message(LogLevel::warning, format, std::forward<Args>(args)...);
}
template <class... Args>
void log_error(fmt::format_string<Args...> format, Args&&... args) {
  log_message(LogLevel::error, format, std::forward<Args>(args)...);
}

}  // namespace ffmpc
