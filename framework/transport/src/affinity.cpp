#include "ffmpc/transport/affinity.hpp"

#include <fmt/format.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

namespace ffmpc::transport {

namespace {

// The thread ids of this process, from /proc/self/task.
std::vector<pid_t> own_threads() {
  std::vector<pid_t> tids;
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    tids.push_back(static_cast<pid_t>(std::stol(task.path().filename().string())));
  }
  if (tids.empty()) tids.push_back(static_cast<pid_t>(::syscall(SYS_gettid)));
  return tids;
}

Result<cpu_set_t> mask_of(pid_t tid) {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  if (::sched_getaffinity(tid, sizeof mask, &mask) != 0) {
    return fail(ErrorKind::runtime,
                fmt::format("sched_getaffinity of thread {}: {}", tid, std::strerror(errno)));
  }
  return mask;
}

std::vector<int> cpus_of(const cpu_set_t& mask) {
  std::vector<int> cpus;
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &mask)) cpus.push_back(c);
  }
  return cpus;
}

}  // namespace

std::string cpu_list(std::span<const int> cpus) {
  std::vector<int> sorted(cpus.begin(), cpus.end());
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  std::string out;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    while (j + 1 < sorted.size() && sorted[j + 1] == sorted[j] + 1) ++j;
    if (!out.empty()) out += ',';
    out += j == i ? fmt::format("{}", sorted[i]) : fmt::format("{}-{}", sorted[i], sorted[j]);
    i = j + 1;
  }
  return out;
}

int machine_cpus() {
  const long n = ::sysconf(_SC_NPROCESSORS_CONF);
  return n > 0 ? static_cast<int>(n) : 0;
}

Result<std::vector<int>> thread_affinity() {
  auto mask = mask_of(0);
  if (!mask) return std::unexpected(mask.error());
  return cpus_of(*mask);
}

Status pin_process(std::span<const int> cpus, std::string_view key) {
  if (cpus.empty()) return {};
  const int machine = machine_cpus();
  cpu_set_t mask;
  CPU_ZERO(&mask);
  for (const int c : cpus) {
    if (c < 0 || c >= CPU_SETSIZE || (machine > 0 && c >= machine)) {
      return fail(ErrorKind::invalid_argument,
                  fmt::format("{}: CPU {} does not exist on this machine (CPUs 0-{})", key, c,
                              machine - 1));
    }
    CPU_SET(c, &mask);
  }
  // The calling thread first: when its cpuset (its cgroup) excludes every CPU asked for,
  // the kernel refuses, and nothing has changed yet.
  const auto tids = own_threads();
  const auto self = static_cast<pid_t>(::syscall(SYS_gettid));
  auto before = mask_of(0);
  if (!before) return std::unexpected(before.error());
  if (::sched_setaffinity(0, sizeof mask, &mask) != 0) {
    auto allowed = cpus_of(*before);
    return fail(ErrorKind::invalid_argument,
                fmt::format("{}: cannot run on CPU {} ({}; this process runs on CPUs {})", key,
                            cpu_list(cpus), std::strerror(errno), cpu_list(allowed)));
  }
  for (const pid_t tid : tids) {
    if (tid == self) continue;
    // A thread that ended since the listing is no error.
    if (::sched_setaffinity(tid, sizeof mask, &mask) != 0 && errno != ESRCH) {
      return fail(ErrorKind::runtime, fmt::format("{}: cannot pin thread {} to CPU {}: {}", key,
                                                  tid, cpu_list(cpus), std::strerror(errno)));
    }
  }
  return {};
}

}  // namespace ffmpc::transport
