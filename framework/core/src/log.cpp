#include "ffmpc/core/log.hpp"

#include <atomic>
#include <cstdio>
#include <cstdlib>

namespace ffmpc {

namespace {

LogLevel initial_level() {
  const char* env = std::getenv("FFMPC_LOG");
  if (env == nullptr) return LogLevel::info;
  return parse_log_level(env).value_or(LogLevel::info);
}

std::atomic<LogLevel>& current_level() {
  static std::atomic<LogLevel> level{initial_level()};
  return level;
}

std::string_view prefix(LogLevel level) {
  switch (level) {
    case LogLevel::debug: return "debug: ";
    case LogLevel::info: return "";
    case LogLevel::warning: return "warning: ";
    case LogLevel::error: return "error: ";
    case LogLevel::off: break;
  }
  return "";
}

}  // namespace

void set_log_level(LogLevel level) {
  current_level().store(level);
}

LogLevel log_level() {
  return current_level().load();
}

std::optional<LogLevel> parse_log_level(std::string_view name) {
  if (name == "debug") return LogLevel::debug;
  if (name == "info") return LogLevel::info;
  if (name == "warning") return LogLevel::warning;
  if (name == "error") return LogLevel::error;
  if (name == "off") return LogLevel::off;
  return std::nullopt;
}

namespace detail {

void write_log(LogLevel level, std::string_view message) {
  // One fwrite per line so that lines of concurrent threads do not interleave.
  const std::string line = fmt::format("ffmpc: {}{}\n", prefix(level), message);
  std::fwrite(line.data(), 1, line.size(), stderr);
}

}  // namespace detail

}  // namespace ffmpc
