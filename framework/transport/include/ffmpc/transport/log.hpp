#pragma once
// Where the nodes write their log lines: rejected messages, watchdog and peer transitions are
// warnings, start-up and recoveries are info. The default sink is the core log (stderr, level
// from `ffmpc -v/-q` or FFMPC_LOG) with a `[<name>]` prefix; the experiment runner or a test
// passes its own.

#include <functional>
#include <string>
#include <string_view>

#include "ffmpc/core/log.hpp"

namespace ffmpc::transport {

using LogSink = std::function<void(LogLevel level, std::string_view line)>;

[[nodiscard]] LogSink core_log(std::string name);

}  // namespace ffmpc::transport
