// `ffmpc plant` + `ffmpc controller` as two processes over Cyclone DDS (loopback config, domains
// 40-49): lockstep equals `ffmpc run`; realtime keeps contact; a killed controller puts the plant
// into safe mode within one watchdog timeout, and transport.log says so.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "child_process.hpp"

namespace {

using ffmpc::transport::testing::ChildProcess;
using ffmpc::transport::testing::read_file;
using namespace std::chrono_literals;

const std::string kExe = FFMPC_EXE;

std::string out_dir(const std::string& name) {
  const std::string dir = std::string(FFMPC_TEST_OUT) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The number after "key": in summary.json (the first occurrence).
double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": *([-+0-9.eE]+|true|false)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) {
    ADD_FAILURE() << "no " << key << " in " << json;
    return NAN;
  }
  if (m[1] == "true") return 1.0;
  if (m[1] == "false") return 0.0;
  return std::stod(m[1]);
}

int run_to_end(const std::vector<std::string>& argv, const std::string& output) {
  auto child = ChildProcess::spawn(argv, output);
  if (!child) return -1000;
  const auto rc = child->wait(240s);
  return rc ? *rc : -1001;
}

// Columns of log.csv (the header, then the rows), as text.
std::vector<std::string> lines(const std::string& path) {
  std::istringstream in(read_file(path));
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<double> column(const std::string& path, const std::string& name) {
  const auto all = lines(path);
  std::vector<double> out;
  if (all.empty()) return out;
  std::istringstream header(all[0]);
  int index = -1, k = 0;
  for (std::string c; std::getline(header, c, ','); ++k) {
    if (c == name) index = k;
  }
  if (index < 0) return out;
  for (std::size_t r = 1; r < all.size(); ++r) {
    std::istringstream row(all[r]);
    std::string c;
    for (int j = 0; j <= index; ++j) std::getline(row, c, ',');
    out.push_back(std::stod(c));
  }
  return out;
}

class Lockstep : public ::testing::TestWithParam<std::pair<std::string, int>> {};

TEST_P(Lockstep, TwoProcessRunEqualsTheInProcessRun) {
  const auto& [formulation, domain] = GetParam();
  const std::string config = "configs/polishing_" + formulation + ".toml";
  const std::string in = out_dir("lockstep_in_" + formulation);
  const std::string split = out_dir("lockstep_split_" + formulation);
  const std::string duration = "plant.duration=1.5";
  ASSERT_EQ(run_to_end({kExe, "run", config, "--set", duration, "--out", in}, in + "/out.txt"), 0)
      << read_file(in + "/out.txt");

  const std::string dom = "transport.domain=" + std::to_string(domain);
  auto controller = ChildProcess::spawn(
      {kExe, "controller", config, "--mode", "lockstep", "--set", duration, "--set", dom},
      split + "/controller.txt");
  ASSERT_TRUE(controller);
  ASSERT_EQ(run_to_end({kExe, "plant", config, "--mode", "lockstep", "--set", duration, "--set",
                        dom, "--out", split},
                       split + "/plant.txt"),
            0)
      << read_file(split + "/plant.txt") << read_file(split + "/controller.txt");
  EXPECT_EQ(controller->wait(30s), std::optional<int>(0)) << read_file(split + "/controller.txt");

  const std::string a = read_file(in + "/summary.json");
  const std::string b = read_file(split + "/summary.json");
  EXPECT_EQ(json_number(b, "plant_cycles"), 3000.0);
  EXPECT_EQ(json_number(b, "safe_mode_cycles"), 0.0) << b;
  for (const char* key : {"E_P_mm", "E_lambda_N", "lambda_max_N", "t_break_pct", "E_tau_Nm"}) {
    EXPECT_NEAR(json_number(a, key), json_number(b, key), 1e-9) << key;
  }
  // The trajectories too, row by row (the log's numbers round-trip).
  for (const char* col : {"q_1", "v_3", "tau_des_2", "lambda_true_z", "p_x", "pref_y"}) {
    const auto x = column(in + "/log.csv", col), y = column(split + "/log.csv", col);
    ASSERT_EQ(x.size(), 3000u) << col;
    ASSERT_EQ(x.size(), y.size()) << col;
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - y[i]));
    EXPECT_LE(worst, 1e-9) << col;
  }
}

INSTANTIATE_TEST_SUITE_P(Formulations, Lockstep,
                         ::testing::Values(std::pair<std::string, int>{"classical", 41},
                                           std::pair<std::string, int>{"torque_feedback", 42},
                                           std::pair<std::string, int>{"force_feedback", 43}),
                         [](const auto& info) { return info.param.first; });

TEST(Realtime, KeepsContact) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  const std::string config = "configs/polishing_force_feedback.toml";
  const std::string out = out_dir("realtime");
  const std::vector<std::string> sets = {"--set", "plant.duration=2.5", "--set",
                                         "transport.domain=44"};
  std::vector<std::string> c = {kExe, "controller", config, "--mode", "realtime"};
  c.insert(c.end(), sets.begin(), sets.end());
  auto controller = ChildProcess::spawn(c, out + "/controller.txt");
  ASSERT_TRUE(controller);
  std::vector<std::string> p = {kExe, "plant", config, "--mode", "realtime", "--out", out};
  p.insert(p.end(), sets.begin(), sets.end());
  const int rc = run_to_end(p, out + "/plant.txt");
  ASSERT_EQ(rc, 0) << read_file(out + "/plant.txt");
  controller->wait(30s);
  // Contact is made in the first second (the approach phase); from 1.5 s on the end effector
  // presses on the table in every cycle.
  const auto t = column(out + "/log.csv", "t");
  const auto f = column(out + "/log.csv", "lambda_true_z");
  ASSERT_EQ(t.size(), 5000u);
  int pressing = 0, counted = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] < 1.5) continue;
    ++counted;
    pressing += f[i] > 1.0 ? 1 : 0;
  }
  EXPECT_GT(counted, 0);
  EXPECT_EQ(pressing, counted) << read_file(out + "/plant.txt");
  EXPECT_EQ(json_number(read_file(out + "/summary.json"), "controller_lost"), 0.0);
}

TEST(Realtime, KilledControllerPutsThePlantInSafeModeWithinOneTimeout) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  const std::string config = "configs/polishing_classical.toml";
  const std::string out = out_dir("killed");
  const std::vector<std::string> sets = {"--set", "plant.duration=3.0",
                                         "--set", "transport.domain=45",
                                         "--set", "transport.timeout_ms=50"};
  std::vector<std::string> c = {kExe, "controller", config, "--mode", "realtime"};
  c.insert(c.end(), sets.begin(), sets.end());
  auto controller = ChildProcess::spawn(c, out + "/controller.txt");
  ASSERT_TRUE(controller);
  std::vector<std::string> p = {kExe, "plant", config, "--mode", "realtime", "--out", out};
  p.insert(p.end(), sets.begin(), sets.end());
  auto plant = ChildProcess::spawn(p, out + "/plant.txt");
  ASSERT_TRUE(plant);
  // Kill the controller once the plant has been commanded for a while.
  const auto until = std::chrono::steady_clock::now() + 60s;
  while (read_file(out + "/transport.log").find("leaving safe mode") == std::string::npos &&
         std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(20ms);
  }
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(controller->stop(SIGKILL), std::optional<int>(-SIGKILL));
  plant->wait(60s);
  const std::string log = read_file(out + "/transport.log");
  // The safe mode before the first command is no trip (nothing to time out); this one is the kill.
  const std::regex trip(
      "t=([0-9.]+) warning: watchdog: no fresh command for ([0-9.]+) ms "
      "\\(timeout ([0-9.]+) ms\\)");
  std::vector<std::smatch> trips;
  for (auto it = std::sregex_iterator(log.begin(), log.end(), trip); it != std::sregex_iterator();
       ++it) {
    trips.push_back(*it);
  }
  ASSERT_GE(trips.size(), 1u) << log;
  const std::smatch& last = trips.back();
  const double age = std::stod(last[2]), timeout = std::stod(last[3]);
  EXPECT_DOUBLE_EQ(timeout, 50.0);
  // Tripped at the first plant cycle after the timeout (0.5 ms cycles, plus scheduling slack).
  EXPECT_GE(age, timeout);
  EXPECT_LE(age, timeout + 5.0) << log;
  EXPECT_GT(std::stod(last[1]), 0.5) << "the trip is the kill, not the start: " << log;
  EXPECT_NE(log.find("controller lost"), std::string::npos) << log;
  EXPECT_GE(json_number(read_file(out + "/summary.json"), "safe_mode_entries"), 1.0);
}

}  // namespace
