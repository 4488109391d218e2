#pragma once
// CPU affinity of a whole process (transport.cpus).
//
// On one host, a controller and a plant that answer each other (lockstep) run fastest on the
// same core: the woken side preempts the waker there at once, while a wake-up sent to another,
// idle core waits for that core to come out of its idle state (tens of microseconds, and in a VM
// often hundreds: the round trip's tail). docs/dds.md, "Latency settings", has the measurements.
// Both nodes pin their process before they create their DDS participant when
// TransportSettings::cpus is not empty, so that Cyclone's threads (which a participant's domain
// starts) are pinned too.

#include <span>
#include <string>
#include <vector>

#include "ffmpc/core/error.hpp"

namespace ffmpc::transport {

// Pins every thread of the calling process to `cpus` (threads started later inherit it from
// their creator). An empty list changes nothing. A CPU that does not exist, or a list of which
// the process's cpuset (its cgroup) allows no CPU, is an error naming `key`, and then
// nothing has changed; of a list partly allowed, the kernel keeps the allowed part.
[[nodiscard]] Status pin_process(std::span<const int> cpus,
                                 std::string_view key = "transport.cpus");

// How many CPUs this machine has (numbered 0 to machine_cpus() - 1); 0 when it cannot tell.
[[nodiscard]] int machine_cpus();

// The CPUs the calling thread may run on, in increasing order.
[[nodiscard]] Result<std::vector<int>> thread_affinity();

// "0", "0-3", "0,2,5-7": a CPU list as the kernel writes it.
[[nodiscard]] std::string cpu_list(std::span<const int> cpus);

}  // namespace ffmpc::transport
