#pragma once
// A small HTTP/1.1 server of the files of one folder (`ffmpc view --serve`): GET and HEAD, one
// request per connection, on 127.0.0.1 only, so that nothing beyond this machine can read it.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>

#include "ffmpc/core/error.hpp"

namespace ffmpc::app {

// The port `ffmpc view --serve` uses when given none.
inline constexpr std::uint16_t default_view_port = 8765;

// Serves `root` until `stop` is set (polled every 100 ms); `port` 0 takes a free one.
// `listening(port)` is called once the socket listens. An error when the port cannot be bound.
[[nodiscard]] Status serve_folder(const std::filesystem::path& root, std::uint16_t port,
                                  const std::atomic<bool>& stop,
                                  const std::function<void(std::uint16_t)>& listening);

}  // namespace ffmpc::app
