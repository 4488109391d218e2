// Two hosts, simulated: two network namespaces joined by a veth pair (10.77.0.1/30 and
// 10.77.0.2/30, reachable only inside that pair). The plant runs in one, the controller in the
// other, Cyclone pinned to each veth with the other end's address as its only peer
// (configs/cyclonedds/two_hosts.xml). Needs root (CAP_SYS_ADMIN and CAP_NET_ADMIN); without it
// the test is skipped and says why. The namespaces are deleted even when the test fails.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <csignal>
#include <string>
#include <vector>

#include "ffmpc_test/child_process.hpp"

namespace ffmpc::transport {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

// Runs a command to completion (bounded); its exit code, or -1 when it could not run in time.
int run(const std::vector<std::string>& argv, const std::string& log) {
  auto child = ChildProcess::spawn(argv, log);
  if (!child) return -1;
  return child->wait(20s).value_or(-1);
}

std::string ip_binary() {
  for (const char* p : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(p, X_OK) == 0) return p;
  }
  return {};
}

// The two namespaces and the veth pair; deleted on destruction (deleting a namespace deletes the
// veth end inside it, and with it the pair).
class NamespacePair {
 public:
  NamespacePair(std::string ip, std::string log) : ip_(std::move(ip)), log_(std::move(log)) {
    const std::string id = std::to_string(::getpid());
    ns_ = {"ffmpc_t" + id + "_a", "ffmpc_t" + id + "_b"};
    veth_ = {"ffv" + id + "a", "ffv" + id + "b"};
  }
  NamespacePair(const NamespacePair&) = delete;
  NamespacePair& operator=(const NamespacePair&) = delete;
  ~NamespacePair() {
    for (std::size_t i = 0; i < created_; ++i) run({ip_, "netns", "del", ns_[i]}, log_);
  }

  // Creates the first namespace only: whether this process may do so at all.
  bool probe() {
    if (run({ip_, "netns", "add", ns_[0]}, log_) != 0) return false;
    created_ = 1;
    return true;
  }

  // The rest of the set-up; false at the first step that fails.
  bool build() {
    if (run({ip_, "netns", "add", ns_[1]}, log_) != 0) return false;
    created_ = 2;
    const std::vector<std::vector<std::string>> steps{
        {ip_, "link", "add", veth_[0], "type", "veth", "peer", "name", veth_[1]},
        {ip_, "link", "set", veth_[0], "netns", ns_[0]},
        {ip_, "link", "set", veth_[1], "netns", ns_[1]},
        {ip_, "-n", ns_[0], "addr", "add", address(0) + "/30", "dev", veth_[0]},
        {ip_, "-n", ns_[1], "addr", "add", address(1) + "/30", "dev", veth_[1]},
        {ip_, "-n", ns_[0], "link", "set", veth_[0], "up"},
        {ip_, "-n", ns_[1], "link", "set", veth_[1], "up"},
        {ip_, "-n", ns_[0], "link", "set", "lo", "up"},
        {ip_, "-n", ns_[1], "link", "set", "lo", "up"},
    };
    for (const auto& step : steps) {
      if (run(step, log_) != 0) return false;
    }
    return true;
  }

  static std::string address(int side) { return side == 0 ? "10.77.0.1" : "10.77.0.2"; }

  // argv that runs `command` in namespace `side`, with Cyclone pinned to its veth end and the
  // other end as peer.
  std::vector<std::string> in_namespace(int side, std::vector<std::string> command) const {
    std::vector<std::string> argv{ip_,
                                  "netns",
                                  "exec",
                                  ns_[side],
                                  "env",
                                  "CYCLONEDDS_URI=file://" FFMPC_SOURCE_DIR
                                  "/configs/cyclonedds/two_hosts.xml",
                                  "FFMPC_DDS_INTERFACE=" + veth_[side],
                                  "FFMPC_DDS_PEER=" + address(1 - side)};
    argv.insert(argv.end(), command.begin(), command.end());
    return argv;
  }

 private:
  std::string ip_;
  std::string log_;
  std::array<std::string, 2> ns_;
  std::array<std::string, 2> veth_;
  std::size_t created_ = 0;
};

TEST(TransportTwoHosts, PlantAndControllerInTwoNetworkNamespaces) {
  const std::string ip = ip_binary();
  if (ip.empty()) GTEST_SKIP() << "skipped: no `ip` command (iproute2) on this machine";
  const std::string setup_log = test::temp_log_path("two_hosts_setup");
  NamespacePair pair(ip, setup_log);
  if (!pair.probe()) {
    GTEST_SKIP() << "skipped: cannot create network namespaces (needs root, CAP_SYS_ADMIN): "
                 << test::read_file(setup_log);
  }
  ASSERT_TRUE(pair.build()) << "veth set-up failed:\n" << test::read_file(setup_log);

  const std::vector<std::string> common{"--domain",         "31",     "--prefix",
                                        "ffmpc_two_hosts_", "--mode", "lockstep"};
  auto peer = [&](std::string role, std::vector<std::string> extra) {
    std::vector<std::string> a{FFMPC_TRANSPORT_PEER, std::move(role)};
    a.insert(a.end(), common.begin(), common.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const std::string controller_log = test::temp_log_path("two_hosts_controller");
  const std::string plant_log = test::temp_log_path("two_hosts_plant");
  auto controller = ChildProcess::spawn(
      pair.in_namespace(1, peer("controller", {"--max-seconds", "60"})), controller_log);
  ASSERT_TRUE(controller);
  auto plant = ChildProcess::spawn(
      pair.in_namespace(0, peer("plant", {"--count", "2000", "--max-seconds", "40"})), plant_log);
  ASSERT_TRUE(plant);
  const auto plant_rc = plant->wait(60s);
  const auto controller_rc = controller->stop(SIGTERM);
  const std::string plant_text = test::read_file(plant_log);
  const std::string controller_text = test::read_file(controller_log);
  std::cerr << "--- plant (10.77.0.1):\n"
            << plant_text << "--- controller (10.77.0.2):\n"
            << controller_text;
  ASSERT_EQ(plant_rc, 0) << plant_text;
  EXPECT_NE(plant_text.find("plant: published 2000 answered 2000 accepted 2000 rejected 0"),
            std::string::npos);
  EXPECT_EQ(controller_rc, 0);
  EXPECT_NE(controller_text.find("controller: accepted 2000 rejected 0 published 2000"),
            std::string::npos);
}

}  // namespace
}  // namespace ffmpc::transport
