// transport.cpus: pin_process moves every thread of the process, a node pins its process before
// Cyclone starts its threads, and bad CPU lists are errors that name the key.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc/core/config.hpp"
#include "ffmpc/transport/affinity.hpp"
#include "ffmpc/transport/controller_node.hpp"
#include "ffmpc/transport/plant_node.hpp"
#include "ffmpc/transport/qos.hpp"
#include "peer_protocol.hpp"

namespace ffmpc::transport {
namespace {

// Cpus_allowed_list of each thread of this process, by "name (tid)".
std::map<std::string, std::string> allowed_per_thread() {
  std::map<std::string, std::string> out;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    std::string name;
    std::ifstream(task.path() / "comm") >> name;
    std::ifstream status(task.path() / "status");
    for (std::string line; std::getline(status, line);) {
      if (line.starts_with("Cpus_allowed_list:")) {
        const auto v = line.find_first_not_of(" \t", line.find(':') + 1);
        out[name + " (" + task.path().filename().string() + ")"] = line.substr(v);
      }
    }
  }
  return out;
}

// The last CPU this process may run on: pinning to it changes something on a machine with more
// than one CPU, and is allowed on any.
int last_allowed_cpu() {
  auto cpus = thread_affinity();
  EXPECT_TRUE(cpus && !cpus->empty());
  return cpus->back();
}

// Puts the process's affinity back when a test ends.
class RestoreAffinity {
 public:
  RestoreAffinity() : cpus_(thread_affinity().value()) {}
  RestoreAffinity(const RestoreAffinity&) = delete;
  RestoreAffinity& operator=(const RestoreAffinity&) = delete;
  ~RestoreAffinity() { EXPECT_TRUE(pin_process(cpus_)); }

 private:
  std::vector<int> cpus_;
};

TEST(TransportAffinity, CpuListIsWrittenAsTheKernelWritesIt) {
  EXPECT_EQ(cpu_list(std::vector<int>{0}), "0");
  EXPECT_EQ(cpu_list(std::vector<int>{5, 0, 1, 2, 7, 8, 2}), "0-2,5,7-8");
  EXPECT_EQ(cpu_list(std::vector<int>{}), "");
}

TEST(TransportAffinity, PinProcessMovesTheThreadsAlreadyRunning) {
  const RestoreAffinity restore;
  std::atomic<bool> stop{false};
  std::thread worker([&] {
    while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  const int cpu = last_allowed_cpu();
  const std::array<int, 1> one{cpu};
  ASSERT_TRUE(pin_process(one));
  const auto allowed = allowed_per_thread();
  EXPECT_GE(allowed.size(), 2u);
  for (const auto& [thread, list] : allowed) EXPECT_EQ(list, std::to_string(cpu)) << thread;
  EXPECT_EQ(thread_affinity().value(), std::vector<int>{cpu});
  // A thread started now inherits it.
  std::vector<int> seen;
  std::thread([&] { seen = thread_affinity().value(); }).join();
  EXPECT_EQ(seen, std::vector<int>{cpu});
  // An empty list changes nothing.
  EXPECT_TRUE(pin_process(std::vector<int>{}));
  EXPECT_EQ(thread_affinity().value(), std::vector<int>{cpu});
  stop = true;
  worker.join();
}

TEST(TransportAffinity, ACpuThatDoesNotExistIsAnErrorNamingTheKeyAndChangesNothing) {
  const auto before = allowed_per_thread();
  const std::array<int, 2> bad{0, 99999};
  const auto e = pin_process(bad);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().message().find("transport.cpus: CPU 99999 does not exist on this machine"),
            std::string::npos)
      << e.error().message();
  EXPECT_EQ(allowed_per_thread(), before);
  const std::array<int, 1> negative{-1};
  EXPECT_FALSE(pin_process(negative, "my.cpus"));
  EXPECT_NE(pin_process(negative, "my.cpus").error().message().find("my.cpus: CPU -1"),
            std::string::npos);
}

TEST(TransportAffinity, ConfigKeyCpus) {
  auto config = Config::parse("[transport]\ncpus = [0]\n", "inline.toml");
  ASSERT_TRUE(config) << config.error().to_string();
  auto read = read_transport_settings(*config->root().table("transport"));
  ASSERT_TRUE(read) << read.error().to_string();
  EXPECT_EQ(read->cpus, std::vector<int>{0});
  EXPECT_TRUE(config->check_unknown_keys());
  auto defaults = Config::parse("[transport]\n", "inline.toml");
  ASSERT_TRUE(defaults);
  EXPECT_TRUE(read_transport_settings(*defaults->root().table("transport"))->cpus.empty());

  for (const auto& [text, why] : std::vector<std::pair<std::string, std::string>>{
           {"[transport]\ncpus = [-1]\n", "must be non-negative"},
           {"[transport]\ncpus = [0, 100000]\n", "lists CPU 100000, but this machine has CPUs 0-"},
           {"[transport]\ncpus = 0\n", "array"},
           {"[transport]\ncpus = [\"0\"]\n", "integer"}}) {
    auto bad = Config::parse(text, "bad.toml");
    ASSERT_TRUE(bad) << text;
    const auto e = read_transport_settings(*bad->root().table("transport"));
    ASSERT_FALSE(e) << text;
    const std::string message = e.error().to_string();
    EXPECT_NE(message.find("bad.toml:2"), std::string::npos) << message;
    EXPECT_NE(message.find("transport.cpus"), std::string::npos) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
  }
  TransportSettings s;
  s.cpus = {-2};
  ASSERT_FALSE(validate(s));
  EXPECT_NE(validate(s).error().message().find("transport.cpus lists CPU -2"), std::string::npos)
      << validate(s).error().message();
}

// A node with transport.cpus pins its whole process, Cyclone's threads included, says so, and a
// plant on one CPU does not spin in its waits.
TEST(TransportAffinity, NodesPinTheirProcessBeforeDdsStartsItsThreads) {
  const RestoreAffinity restore;
  TransportSettings s;
  s.domain = 16;
  s.topic_prefix = "ffmpc_affinity_" + std::to_string(::getpid()) + "_";
  s.cpus = {last_allowed_cpu()};
  std::vector<std::string> lines;
  const LogSink log = [&](LogLevel, std::string_view line) { lines.emplace_back(line); };
  auto plant = PlantNode::create(
      s, test_dims(), [](const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) { tau.setZero(); },
      log);
  ASSERT_TRUE(plant) << plant.error().to_string();
  auto controller = ControllerNode::create(s, test_dims(), log);
  ASSERT_TRUE(controller) << controller.error().to_string();
  // Cyclone's threads name themselves once running: wait (bounded) until the receive thread has.
  std::map<std::string, std::string> allowed;
  bool cyclone = false;
  for (int i = 0; i < 500 && !cyclone; ++i) {
    if (i > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    allowed = allowed_per_thread();
    for (const auto& [thread, list] : allowed) cyclone = cyclone || thread.starts_with("recvUC");
  }
  EXPECT_TRUE(cyclone) << "no Cyclone receive thread among " << allowed.size() << " threads";
  for (const auto& [thread, list] : allowed) EXPECT_EQ(list, std::to_string(s.cpus[0])) << thread;
  EXPECT_EQ((*plant)->settings().wait_spin.count(), 0);
  const std::string pinned = "pinned to CPU " + std::to_string(s.cpus[0]) + " (transport.cpus)";
  int said = 0;
  for (const auto& line : lines) said += line.find(pinned) != std::string::npos ? 1 : 0;
  EXPECT_EQ(said, 2) << "both nodes' start-up lines";

  // A CPU the machine does not have: the node is not created.
  TransportSettings bad = s;
  bad.cpus = {99999};
  bad.domain = 17;
  const auto none = ControllerNode::create(bad, test_dims());
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().message().find("transport.cpus: CPU 99999"), std::string::npos)
      << none.error().message();
}

}  // namespace
}  // namespace ffmpc::transport
