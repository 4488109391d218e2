#include "plans_reader.hpp"

#include <fmt/format.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <iterator>

#include "ffmpc/core/try.hpp"

namespace ffmpc::app {
namespace {

std::unexpected<Error> plans_error(const std::filesystem::path& path, std::string message) {
  Error e(ErrorKind::parse, std::move(message));
  e.at(path.string(), 1);
  return std::unexpected(std::move(e));
}

}  // namespace

Result<RecordedPlans> read_plans(const std::filesystem::path& path) {
  static_assert(std::endian::native == std::endian::little, "plans.bin is little-endian");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(ErrorKind::io, fmt::format("cannot read '{}'", path.string()));
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t newline = bytes.find('\n');
  if (newline == std::string::npos) {
    return plans_error(path, "no header line: not a plans file of `[log] plans = true`");
  }
  RecordedPlans plans;
  auto header = parse_json(std::string_view(bytes).substr(0, newline), path.string());
  if (!header || !header->is_object() || header->value("format", "") != "ffmpc-plans") {
    return plans_error(path,
                       "the first line is not an ffmpc-plans header (format \"ffmpc-plans\")");
  }
  plans.header = std::move(*header);
  const Json& h = plans.header;
  const auto integer = [&](const char* key) -> Result<long long> {
    if (!h.contains(key) || !h[key].is_number_integer() || h[key].get<long long>() < 0) {
      return plans_error(path, fmt::format("the header's '{}' is not a count", key));
    }
    return h[key].get<long long>();
  };
  const auto version = FFMPC_TRY(integer("version"));
  if (version != 1) {
    return plans_error(path, fmt::format("version {} (this ffmpc reads version 1)", version));
  }
  plans.nodes = static_cast<int>(FFMPC_TRY(integer("nodes")));
  plans.nq = static_cast<int>(FFMPC_TRY(integer("nq")));
  plans.record_doubles = static_cast<std::size_t>(FFMPC_TRY(integer("record_doubles")));
  const std::size_t expected = 1 + static_cast<std::size_t>(plans.nodes) * (7 + plans.nq);
  if (plans.nodes < 1 || plans.record_doubles != expected) {
    return plans_error(path, fmt::format("record_doubles = {} with nodes = {} and nq = {} (a "
                                         "record is 1 + nodes * (7 + nq) = {} doubles)",
                                         plans.record_doubles, plans.nodes, plans.nq, expected));
  }
  if (!h.contains("record") || !h["record"].is_array() || h["record"].size() != expected ||
      h["record"][0] != "t" || h["record"][1] != "time_0" || h["record"][2] != "p_x_0" ||
      h["record"][5] != "lambda_x_0") {
    return plans_error(path, fmt::format("the header's 'record' is not the {} column names t, "
                                         "time_0, p_x_0, ..., lambda_x_0, ...",
                                         expected));
  }
  const std::size_t body = bytes.size() - newline - 1;
  const std::size_t record_bytes = expected * sizeof(double);
  plans.dropped_bytes = body % record_bytes;
  plans.values.resize((body / record_bytes) * expected);
  std::memcpy(plans.values.data(), bytes.data() + newline + 1,
              plans.values.size() * sizeof(double));
  return plans;
}

}  // namespace ffmpc::app
