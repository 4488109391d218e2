#include "static_server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>

#include "ffmpc/core/log.hpp"

namespace ffmpc::app {
namespace {

namespace fs = std::filesystem;

class Socket {
 public:
  explicit Socket(int fd) : fd_(fd) {}
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  ~Socket() {
    if (fd_ >= 0) ::close(fd_);
  }
  [[nodiscard]] int fd() const { return fd_; }

 private:
  int fd_;
};

std::string_view content_type(const fs::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  return "application/octet-stream";
}

// The file under `root` a request target names ("/" is index.html), or nullopt for a target
// that leaves the folder or is malformed.
std::optional<fs::path> target_file(const fs::path& root, std::string_view target) {
  target = target.substr(0, target.find_first_of("?#"));
  if (!target.starts_with('/')) return std::nullopt;
  std::string decoded;
  for (std::size_t i = 0; i < target.size(); ++i) {
    if (target[i] == '%' && i + 2 < target.size()) {
      unsigned value = 0;
      if (std::sscanf(std::string(target.substr(i + 1, 2)).c_str(), "%2x", &value) != 1) {
        return std::nullopt;
      }
      decoded += static_cast<char>(value);
      i += 2;
    } else {
      decoded += target[i];
    }
  }
  const fs::path relative = fs::path(decoded).relative_path().lexically_normal();
  for (const fs::path& part : relative) {
    if (part == "..") return std::nullopt;
  }
  fs::path file = root / relative;
  std::error_code ec;
  if (relative.empty() || fs::is_directory(file, ec)) file /= "index.html";
  return file;
}

void send_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n <= 0) return;
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void respond(int fd, int status, std::string_view reason, std::string_view type,
             std::string_view body, bool head) {
  send_all(fd, fmt::format("HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\n"
                           "Cache-Control: no-cache\r\nConnection: close\r\n\r\n",
                           status, reason, type, body.size()));
  if (!head) send_all(fd, body);
}

void answer(int fd, const fs::path& root) {
  // The request line and headers, read until the blank line (bounded: no body is accepted).
  std::string request;
  char buffer[4096];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2000) <= 0) return;
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) return;
    request.append(buffer, static_cast<std::size_t>(n));
  }
  const std::string_view line = std::string_view(request).substr(0, request.find("\r\n"));
  const std::size_t a = line.find(' ');
  const std::size_t b = line.find(' ', a + 1);
  if (a == std::string_view::npos || b == std::string_view::npos) {
    return respond(fd, 400, "Bad Request", "text/plain", "bad request\n", false);
  }
  const std::string_view method = line.substr(0, a);
  const bool head = method == "HEAD";
  if (method != "GET" && !head) {
    return respond(fd, 405, "Method Not Allowed", "text/plain", "GET or HEAD only\n", false);
  }
  const auto file = target_file(root, line.substr(a + 1, b - a - 1));
  std::ifstream in;
  if (file) in.open(*file, std::ios::binary);
  if (!file || !in) {
    log_debug("404 {}", std::string(line));
    return respond(fd, 404, "Not Found", "text/plain", "not found\n", head);
  }
  const std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  respond(fd, 200, "OK", content_type(*file), body, head);
}

}  // namespace

Status serve_folder(const fs::path& root, std::uint16_t port, const std::atomic<bool>& stop,
                    const std::function<void(std::uint16_t)>& listening) {
  const Socket server(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (server.fd() < 0) {
    return fail(ErrorKind::io, fmt::format("cannot open a socket: {}", std::strerror(errno)));
  }
  const int yes = 1;
  ::setsockopt(server.fd(), SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(server.fd(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0 ||
      ::listen(server.fd(), 16) != 0) {
    return fail(ErrorKind::io,
                fmt::format("cannot listen on 127.0.0.1:{}: {}{}", port, std::strerror(errno),
                            errno == EADDRINUSE ? " (give another port: --serve PORT)" : ""));
  }
  socklen_t length = sizeof address;
  ::getsockname(server.fd(), reinterpret_cast<sockaddr*>(&address), &length);
  listening(ntohs(address.sin_port));
  while (!stop.load()) {
    pollfd p{server.fd(), POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const Socket client(::accept4(server.fd(), nullptr, nullptr, SOCK_CLOEXEC));
    if (client.fd() >= 0) answer(client.fd(), root);
  }
  return {};
}

}  // namespace ffmpc::app
