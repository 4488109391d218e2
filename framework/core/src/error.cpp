#include "ffmpc/core/error.hpp"

#include <algorithm>
#include <numeric>

namespace ffmpc {

std::string_view to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::invalid_argument: return "invalid argument";
    case ErrorKind::not_found: return "not found";
    case ErrorKind::parse: return "parse error";
    case ErrorKind::config: return "config error";
    case ErrorKind::plugin: return "plugin error";
    case ErrorKind::io: return "i/o error";
    case ErrorKind::transport: return "transport error";
    case ErrorKind::runtime: return "runtime error";
  }
  return "error";
}

namespace {

// The innermost entry that still lacks `field`, so that at() and key() fill one location
// before a new "while ..." entry is started.
ErrorContext& innermost(std::vector<ErrorContext>& chain) {
  if (chain.empty()) chain.emplace_back();
  return chain.front();
}

std::string location(const ErrorContext& c) {
  std::string out = c.file;
  if (!c.file.empty() && c.line > 0) {
    out += ":" + std::to_string(c.line);
    if (c.column > 0) out += ":" + std::to_string(c.column);
  }
  return out;
}

}  // namespace

Error& Error::at(std::string file, int line, int column) & {
  ErrorContext& c = innermost(context_);
  if (c.file.empty()) {
    c.file = std::move(file);
    c.line = line;
    c.column = column;
  } else {
    context_.push_back(ErrorContext{std::move(file), line, column, {}, {}});
  }
  return *this;
}
Error&& Error::at(std::string file, int line, int column) && {
  return std::move(at(std::move(file), line, column));
}

Error& Error::key(std::string key_path) & {
  ErrorContext& c = innermost(context_);
  if (c.key_path.empty()) {
    c.key_path = std::move(key_path);
  } else {
    context_.push_back(ErrorContext{{}, 0, 0, std::move(key_path), {}});
  }
  return *this;
}
Error&& Error::key(std::string key_path) && {
  return std::move(key(std::move(key_path)));
}

Error& Error::note(std::string text) & {
  context_.push_back(ErrorContext{{}, 0, 0, {}, std::move(text)});
  return *this;
}
Error&& Error::note(std::string text) && {
  return std::move(note(std::move(text)));
}

bool Error::is_input_error() const {
  switch (kind_) {
    case ErrorKind::invalid_argument:
    case ErrorKind::not_found:
    case ErrorKind::parse:
    case ErrorKind::config:
    case ErrorKind::plugin: return true;
    case ErrorKind::io:
    case ErrorKind::transport:
    case ErrorKind::runtime: return false;
  }
  return false;
}

std::string Error::to_string() const {
  std::string out;
  const ErrorContext* first = context_.empty() ? nullptr : &context_.front();
  if (first != nullptr && !first->file.empty()) out += location(*first) + ": ";
  out += "error: " + message_;
  if (first != nullptr && !first->key_path.empty() &&
      message_.find(first->key_path) == std::string::npos) {
    out += " [" + first->key_path + "]";
  }
  if (first != nullptr && !first->note.empty()) out += "\n  note: " + first->note;
  for (std::size_t i = 1; i < context_.size(); ++i) {
    const ErrorContext& c = context_[i];
    std::string line = location(c);
    if (!c.key_path.empty())
      line += (line.empty() ? "" : ": ") + std::string("in '") + c.key_path + "'";
    if (!c.note.empty()) line += (line.empty() ? "" : ": ") + c.note;
    out += "\n  note: " + line;
  }
  return out;
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t substitution = diagonal + (a[i - 1] == b[j - 1] ? 0 : 1);
      row[j] = std::min({above + 1, row[j - 1] + 1, substitution});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::vector<std::string> closest_names(std::string_view name,
                                       const std::vector<std::string>& candidates,
                                       std::size_t max_results) {
  // A candidate is "close" when at most a third of its characters (and at least 2) differ.
  std::vector<std::pair<std::size_t, std::string>> scored;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    const std::size_t limit = std::max<std::size_t>(2, std::max(name.size(), c.size()) / 3);
    if (d <= limit) scored.emplace_back(d, c);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < scored.size() && i < max_results; ++i)
    out.push_back(scored[i].second);
  return out;
}

std::string did_you_mean(std::string_view name, const std::vector<std::string>& candidates) {
  const std::vector<std::string> close = closest_names(name, candidates);
  if (close.empty()) return {};
  if (close.size() == 1) return "; did you mean '" + close.front() + "'?";
  std::string out = "; did you mean one of ";
  for (std::size_t i = 0; i < close.size(); ++i) out += (i ? ", '" : "'") + close[i] + "'";
  return out + "?";
}

}  // namespace ffmpc
