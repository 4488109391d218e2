// examples/driver_c, the reference driver written from docs/protocol.md alone, driven by the
// real `ffmpc controller` for 1000 lockstep states: every state answered, both sides end cleanly.

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "ffmpc_test/child_process.hpp"

namespace {

using ffmpc::test::ChildProcess;
using ffmpc::test::read_file;
using namespace std::chrono_literals;

TEST(DriverC, TheControllerDrivesItFor1000States) {
  const std::string out = std::string(FFMPC_TEST_OUT) + "/driver_c";
  std::filesystem::remove_all(out);
  std::filesystem::create_directories(out);
  const std::string domain = "64";
  const std::string prefix = "ffmpc_driver_c_" + std::to_string(::getpid()) + "_";
  auto controller = ChildProcess::spawn(
      {FFMPC_EXE, "controller", "configs/polishing_classical.toml", "--set",
       "transport.domain=" + domain, "--set", "transport.topic_prefix=\"" + prefix + "\""},
      out + "/controller.txt");
  ASSERT_TRUE(controller);
  // The config's initial joint positions ([robot] q0: the iiwa with A7 locked, six joints); a
  // heavy integrator (I = 5 kg m^2) so that the arm, which has no gravity here, moves slowly.
  auto driver = ChildProcess::spawn(
      {FFMPC_DRIVER_C, "--domain", domain, "--prefix", prefix, "--states", "1000", "--inertia", "5",
       "--q0", "0,1.0471975511965976,0,-1.1344640137963142,0.2,0.7853981633974483"},
      out + "/driver.txt");
  ASSERT_TRUE(driver);
  // Generous: on a loaded machine the controller's offline solve and 250 MPC solves take a while.
  const auto driver_rc = driver->wait(240s);
  const auto controller_rc = controller->wait(60s);
  const std::string driver_out = read_file(out + "/driver.txt");
  const std::string controller_out = read_file(out + "/controller.txt");
  ASSERT_EQ(driver_rc, 0) << driver_out << controller_out;
  EXPECT_NE(driver_out.find("driver_c: published 1000 answered 1000"), std::string::npos)
      << driver_out;
  EXPECT_EQ(driver_out.find("notice"), std::string::npos) << driver_out;
  ASSERT_EQ(controller_rc, 0) << controller_out;
  EXPECT_NE(controller_out.find("1000 states accepted, 0 rejected"), std::string::npos)
      << controller_out;
  EXPECT_NE(controller_out.find("1000 commands published"), std::string::npos) << controller_out;
  EXPECT_NE(controller_out.find("ended: the plant ran the configured duration"), std::string::npos)
      << controller_out;
}

}  // namespace
