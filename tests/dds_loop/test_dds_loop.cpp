// `ffmpc plant` + `ffmpc controller` as two processes over Cyclone DDS (loopback config, domains
// 40-62; 62 for the controller without a plant plugin): lockstep equals `ffmpc run` on every column
// of its log, with either side on its receive or main thread, and with a controller that has no
// plant plugin; realtime keeps contact, with the held and with the Riccati command, and reports its
// deadline misses; a killed controller puts the plant into safe mode within one timeout, and
// transport.log says so; a killed plant ends the controller with exit 1. Rejections through the
// real binaries: this test plays the other side with raw DDS writers (non-finite and stale states,
// a foreign protocol version). SIGINT ends `ffmpc plant` with a flushed log and a summary that says
// so (`ffmpc run`'s SIGINT test is in tests/apps). The plant's safety layer against a controller
// sending 10x the torque limits or a square wave at them (domains 60-61). One writer per topic: a
// second participant's command or state with seq 2^64-1 is ignored (domains 72-73). DDS Security
// (keys made by scripts/dds_security_keys): lockstep equals `ffmpc run` with it on (domain 74); a
// rogue command publisher reaches the plant without it (75) and never with it: without
// credentials (76), with an identity not permitted to write commands (78), on a stack that skips
// its own check (79); a peer of another CA reported and never matched (80); a permissions
// document of another identity stops the node with Cyclone's reason (81).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "ffmpc/transport/channel.hpp"
#include "ffmpc/transport/qos.hpp"
#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"

namespace {

using ffmpc::test::ChildProcess;
using ffmpc::test::read_file;
using namespace std::chrono_literals;

const std::string kExe = FFMPC_EXE;

std::string out_dir(const std::string& name) {
  const std::string dir = std::string(FFMPC_TEST_OUT) + "/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The number (a boolean as 1 or 0) of the first member `key` of a summary.json's text.
double json_number(const std::string& json, const std::string& key) {
  return ffmpc::test::number_at(ffmpc::test::parse_json(json, "summary.json"), key);
}

int run_to_end(const std::vector<std::string>& argv, const std::string& output) {
  auto child = ChildProcess::spawn(argv, output);
  if (!child) return -1000;
  const auto rc = child->wait(240s);
  return rc ? *rc : -1001;
}

// `ffmpc controller|plant CONFIG [--mode MODE] [--out OUT] SETS...` (`--out` for the plant).
std::vector<std::string> side_args(const std::string& side, const std::string& config,
                                   const std::string& mode, const std::vector<std::string>& sets,
                                   const std::string& out) {
  std::vector<std::string> argv = {kExe, side, config};
  if (!mode.empty()) argv.insert(argv.end(), {"--mode", mode});
  if (side == "plant") argv.insert(argv.end(), {"--out", out});
  argv.insert(argv.end(), sets.begin(), sets.end());
  return argv;
}

// Starts one side; its output goes to OUT/<side>.txt.
std::optional<ChildProcess> start(const std::string& side, const std::string& config,
                                  const std::string& mode, const std::vector<std::string>& sets,
                                  const std::string& out) {
  return ChildProcess::spawn(side_args(side, config, mode, sets, out), out + "/" + side + ".txt");
}

// Runs the plant to its end (240 s at most): its exit code.
int run_plant(const std::string& config, const std::string& mode,
              const std::vector<std::string>& sets, const std::string& out) {
  return run_to_end(side_args("plant", config, mode, sets, out), out + "/plant.txt");
}

template <class Done>
bool wait_until(Done done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

// Waits (60 s at most) until the plant leaves its first safe mode: it is being commanded.
bool commanded(const std::string& out) {
  return wait_until(
      [&] {
        return read_file(out + "/transport.log").find("leaving safe mode") != std::string::npos;
      },
      60s);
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

// Every column of every row of two log.csv files agrees to `tolerance` (the headers equal).
void expect_logs_equal(const std::string& expected, const std::string& actual, double tolerance) {
  const auto a = lines(expected), b = lines(actual);
  ASSERT_FALSE(a.empty()) << expected;
  ASSERT_EQ(a.size(), b.size()) << "rows of " << actual;
  ASSERT_EQ(a[0], b[0]) << "header of " << actual;
  std::istringstream header(a[0]);
  int columns = 0;
  for (std::string c; std::getline(header, c, ',');) {
    const auto x = column(expected, c), y = column(actual, c);
    ASSERT_EQ(x.size(), y.size()) << c;
    double worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - y[i]));
    EXPECT_LE(worst, tolerance) << c;
    ++columns;
  }
  EXPECT_GT(columns, 30) << "the header of " << expected;
}

// --- DDS Security (docs/protocol.md, "Security") ------------------------------------------------

// The files of scripts/dds_security_keys (a CA of their own, `name`), made once per test process
// in a temporary folder (removed at exit); `dir` empty and the reason in `why` when they cannot be
// made.
struct SecurityKeys {
  std::filesystem::path dir;
  std::string why;
  explicit SecurityKeys(const std::string& name) {
    if (ffmpc::transport::security_plugin_dir().empty()) {
      why = "this build found no Cyclone DDS Security plugins (libdds_security_auth.so)";
      return;
    }
    const auto made = std::filesystem::temp_directory_path() /
                      fmt::format("ffmpc_dds_security_{}_{}", name, ::getpid());
    const std::string out = std::string(FFMPC_TEST_OUT) + "/dds_security_keys_" + name + ".txt";
    if (run_to_end({"/bin/bash", "scripts/dds_security_keys", made.string()}, out) != 0) {
      why = "scripts/dds_security_keys failed: " + read_file(out);
      return;
    }
    dir = made;
  }
  SecurityKeys(const SecurityKeys&) = delete;
  SecurityKeys& operator=(const SecurityKeys&) = delete;
  ~SecurityKeys() {
    std::error_code ec;
    if (!dir.empty()) std::filesystem::remove_all(dir, ec);
  }
};

const SecurityKeys& security_keys() {
  static const SecurityKeys keys("ca");
  return keys;
}

// The same identities of another CA.
const SecurityKeys& other_ca_keys() {
  static const SecurityKeys keys("other_ca");
  return keys;
}

// `--set transport.security.*` for the files of `f`.
std::vector<std::string> security_sets(const ffmpc::transport::SecurityFiles& f) {
  std::vector<std::string> sets;
  for (const auto& [key, path] : {std::pair{"governance", f.governance},
                                  {"permissions", f.permissions},
                                  {"permissions_ca", f.permissions_ca},
                                  {"identity_ca", f.identity_ca},
                                  {"identity_certificate", f.identity_certificate},
                                  {"private_key", f.private_key}}) {
    sets.insert(sets.end(),
                {"--set", fmt::format("transport.security.{}=\"{}\"", key, path.string())});
  }
  return sets;
}

// `sets` and, when `secure`, the security sets of `identity` of `keys`.
std::vector<std::string> with_identity(std::vector<std::string> sets, bool secure,
                                       const std::string& identity,
                                       const SecurityKeys& keys = security_keys()) {
  if (!secure) return sets;
  const auto more = security_sets(ffmpc::transport::security_files_in(keys.dir, identity));
  sets.insert(sets.end(), more.begin(), more.end());
  return sets;
}

// The formulation, the DDS domain, the controller's transport.controller_dispatch, the
// plant's transport.plant_dispatch ("auto": the receive thread in lockstep; "main_thread": the
// wake-up of that side's main thread per cycle), transport.cpus for both (empty: not set) and
// whether both run with DDS Security (the plant's and the controller's identity).
struct LockstepCase {
  std::string formulation;
  int domain = 0;
  std::string dispatch = "auto";
  std::string plant_dispatch = "auto";
  std::string cpus{};
  bool secure = false;
  [[nodiscard]] std::string name() const {
    return formulation + (dispatch == "auto" ? "" : "_" + dispatch) +
           (plant_dispatch == "auto" ? "" : "_plant_" + plant_dispatch) +
           (cpus.empty() ? "" : "_pinned") + (secure ? "_secure" : "");
  }
};

void PrintTo(const LockstepCase& c, std::ostream* os) {
  *os << c.name() << " (domain " << c.domain << ")";
}

class Lockstep : public ::testing::TestWithParam<LockstepCase> {};

TEST_P(Lockstep, TwoProcessRunEqualsTheInProcessRun) {
  const auto& [formulation, domain, dispatch, plant_dispatch, cpus, secure] = GetParam();
  if (secure && security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  const std::string config = "configs/polishing_" + formulation + ".toml";
  const std::string in = out_dir("lockstep_in_" + GetParam().name());
  const std::string split = out_dir("lockstep_split_" + GetParam().name());
  const std::string duration = "plant.duration=1.5";
  ASSERT_EQ(run_to_end({kExe, "run", config, "--set", duration, "--out", in}, in + "/out.txt"), 0)
      << read_file(in + "/out.txt");

  const std::string dom = "transport.domain=" + std::to_string(domain);
  // A generous watchdog: a slow solve (a sanitizer build, a loaded machine) must not put the
  // plant into safe mode, which would end the equality this test is about.
  const std::string timeout = "transport.timeout_ms=5000";
  std::vector<std::string> sets = {"--set", duration,
                                   "--set", dom,
                                   "--set", timeout,
                                   "--set", "transport.controller_dispatch=\"" + dispatch + "\"",
                                   "--set", "transport.plant_dispatch=\"" + plant_dispatch + "\""};
  if (!cpus.empty()) sets.insert(sets.end(), {"--set", "transport.cpus=" + cpus});
  const auto started = std::chrono::steady_clock::now();
  auto controller =
      start("controller", config, "lockstep", with_identity(sets, secure, "controller"), split);
  ASSERT_TRUE(controller);
  ASSERT_EQ(run_plant(config, "lockstep", with_identity(sets, secure, "plant"), split), 0)
      << read_file(split + "/plant.txt") << read_file(split + "/controller.txt");
  EXPECT_EQ(controller->wait(30s), std::optional<int>(0)) << read_file(split + "/controller.txt");
  // Off a terminal each side prints a progress line per 10 % of the run, or per 10 s.
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (const std::string side : {"plant", "controller"}) {
    std::istringstream text(read_file(split + "/" + side + ".txt"));
    int lines = 0;
    for (std::string line; std::getline(text, line);) {
      lines += line.rfind(side + ": ", 0) == 0 && line.find(" %") != std::string::npos ? 1 : 0;
    }
    EXPECT_GE(lines, 5) << read_file(split + "/" + side + ".txt");
    EXPECT_LE(lines, 11 + static_cast<int>(wall / 10.0)) << read_file(split + "/" + side + ".txt");
  }
  if (secure) {
    for (const char* side : {"/plant.txt", "/controller.txt"}) {
      EXPECT_NE(read_file(split + side).find("DDS Security on (identity"), std::string::npos)
          << side << ": " << read_file(split + side);
    }
  }
  if (!cpus.empty()) {
    // Both sides say so at start-up (the node pins its process before DDS starts its threads).
    for (const char* side : {"/plant.txt", "/controller.txt"}) {
      EXPECT_NE(read_file(split + side).find("pinned to CPU 0 (transport.cpus)"), std::string::npos)
          << side << ": " << read_file(split + side);
    }
  }

  const std::string a = read_file(in + "/summary.json");
  const std::string b = read_file(split + "/summary.json");
  EXPECT_EQ(json_number(b, "plant_cycles"), 3000.0);
  EXPECT_EQ(json_number(b, "safe_mode_cycles"), 0.0) << b;
  for (const char* key : {"E_P_mm", "E_lambda_N", "lambda_max_N", "t_break_pct", "E_tau_Nm"}) {
    EXPECT_NEAR(json_number(a, key), json_number(b, key), 1e-9) << key;
  }
  // The trajectories too, every column row by row (the log's numbers round-trip): the plant's own
  // columns, and the references and solver figures that came with the commands.
  EXPECT_EQ(column(split + "/log.csv", "t").size(), 3000u);
  expect_logs_equal(in + "/log.csv", split + "/log.csv", 1e-9);
}

INSTANTIATE_TEST_SUITE_P(
    Formulations, Lockstep,
    ::testing::Values(LockstepCase{"classical", 41}, LockstepCase{"torque_feedback", 42},
                      LockstepCase{"force_feedback", 43},
                      LockstepCase{"force_feedback", 54, "main_thread"},
                      LockstepCase{"classical", 56, "auto", "main_thread"},
                      LockstepCase{"torque_feedback", 57, "auto", "main_thread"},
                      LockstepCase{"force_feedback", 58, "auto", "main_thread"},
                      // Both processes on CPU 0: the same run, alternating on one core.
                      LockstepCase{"force_feedback", 47, "auto", "auto", "[0]"},
                      // Both with DDS Security: authenticated, access-controlled, encrypted.
                      LockstepCase{"force_feedback", 74, "auto", "auto", "", true}),
    [](const auto& info) { return info.param.name(); });

// The controller process needs no plant plugin: a copy of the ffmpc binary and of the framework's
// libraries outside the build tree (LD_LIBRARY_PATH points the copy at the copied libraries, so
// that the loader, finding its plugins from libffmpc_plugin's folder, does not search the build's
// plugin folder) with FFMPC_PLUGIN_PATH = a folder of every plugin but sim_bullet cannot run the
// experiment in process, but runs its controller against `ffmpc plant` in lockstep, and the run
// equals the in-process one.
TEST(LockstepController, RunsWithoutThePlantPlugin) {
  const std::string config = "configs/polishing_classical.toml";
  const std::string in = out_dir("no_plant_plugin_in");
  const std::string split = out_dir("no_plant_plugin_split");
  const std::string duration = "plant.duration=0.5";
  ASSERT_EQ(run_to_end({kExe, "run", config, "--set", duration, "--out", in}, in + "/out.txt"), 0)
      << read_file(in + "/out.txt");

  const std::filesystem::path root = out_dir("no_plant_plugin");
  std::filesystem::create_directories(root / "bin");
  std::filesystem::create_directories(root / "plugins");
  const std::filesystem::path exe = root / "bin" / "ffmpc";
  std::filesystem::copy_file(kExe, exe);
  std::filesystem::create_directories(root / "lib");
  for (const auto& entry : std::filesystem::directory_iterator(
           std::filesystem::path(kExe).parent_path() / ".." / "lib")) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("libffmpc_") || name.find(".so") == std::string::npos) continue;
    std::filesystem::copy(entry.path(), root / "lib" / name,
                          std::filesystem::copy_options::copy_symlinks);
  }
  int linked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(FFMPC_PLUGIN_DIR)) {
    const std::string name = entry.path().filename().string();
    if (!name.starts_with("ffmpc_plugin_") || !name.ends_with(".so")) continue;
    if (name == "ffmpc_plugin_sim_bullet.so") continue;
    std::filesystem::create_symlink(entry.path(), root / "plugins" / name);
    ++linked;
  }
  ASSERT_GE(linked, 3) << "the formulation plugins in " << FFMPC_PLUGIN_DIR;

  const std::vector<std::string> sets = {
      "--set", duration, "--set", "transport.domain=62", "--set", "transport.timeout_ms=5000"};
  // The copy's search path is FFMPC_PLUGIN_PATH alone: `ffmpc run` cannot find the plant there.
  ASSERT_EQ(::setenv("FFMPC_PLUGIN_PATH", (root / "plugins").c_str(), 1), 0);
  ASSERT_EQ(::setenv("LD_LIBRARY_PATH", (root / "lib").c_str(), 1), 0);
  const int in_process =
      run_to_end({exe.string(), "run", config, "--set", duration, "--out", split + "/run"},
                 split + "/run.txt");
  std::vector<std::string> argv = side_args("controller", config, "lockstep", sets, split);
  argv[0] = exe.string();
  auto controller = ChildProcess::spawn(argv, split + "/controller.txt");
  ::unsetenv("FFMPC_PLUGIN_PATH");
  ::unsetenv("LD_LIBRARY_PATH");
  EXPECT_EQ(in_process, 2) << read_file(split + "/run.txt");
  EXPECT_NE(read_file(split + "/run.txt").find("sim_bullet"), std::string::npos)
      << read_file(split + "/run.txt");
  ASSERT_TRUE(controller);
  // The plant: the build tree's binary, with its own plugin folder.
  ASSERT_EQ(run_plant(config, "lockstep", sets, split), 0)
      << read_file(split + "/plant.txt") << read_file(split + "/controller.txt");
  EXPECT_EQ(controller->wait(30s), std::optional<int>(0)) << read_file(split + "/controller.txt");
  EXPECT_EQ(column(split + "/log.csv", "t").size(), 1000u);
  expect_logs_equal(in + "/log.csv", split + "/log.csv", 1e-9);
}

// One realtime run of the polishing experiment (force feedback, 2.5 s) with `command` ("hold" or
// "riccati"), both processes spawned here; what the plant logged.
struct RealtimeRun {
  int plant_rc = 0;
  std::optional<int> controller_rc;
  std::string out, summary;
  std::vector<double> t, lambda_z;
};

RealtimeRun run_realtime(const std::string& name, int domain, const std::string& command,
                         const std::string& dispatch = "auto") {
  RealtimeRun r;
  const std::string config = "configs/polishing_force_feedback.toml";
  r.out = out_dir(name);
  const std::vector<std::string> sets = {
      "--set", "plant.duration=2.5",
      "--set", "transport.domain=" + std::to_string(domain),
      "--set", "controller.command=\"" + command + "\"",
      "--set", "transport.controller_dispatch=\"" + dispatch + "\""};
  auto controller = start("controller", config, "realtime", sets, r.out);
  if (!controller) {
    r.plant_rc = -1002;
    return r;
  }
  r.plant_rc = run_plant(config, "realtime", sets, r.out);
  r.controller_rc = controller->wait(30s);
  r.summary = read_file(r.out + "/summary.json");
  r.t = column(r.out + "/log.csv", "t");
  r.lambda_z = column(r.out + "/log.csv", "lambda_true_z");
  return r;
}

// Contact is made in the first second (the approach phase); from 1.5 s on the end effector should
// press on the table in every cycle: {cycles pressing (lambda_z > 1 N), cycles counted}.
std::pair<int, int> pressing_from_1_5_s(const RealtimeRun& r) {
  int pressing = 0, counted = 0;
  for (std::size_t i = 0; i < r.t.size() && i < r.lambda_z.size(); ++i) {
    if (r.t[i] < 1.5) continue;
    ++counted;
    pressing += r.lambda_z[i] > 1.0 ? 1 : 0;
  }
  return {pressing, counted};
}

// Realtime keeps contact. With the Riccati command the plant applies the gain at its own rate
// between plans, which bridges late or missing plans: contact is asserted whatever the machine's
// load. With the held command contact depends on the plans arriving in time (on a loaded machine
// the plans come late, the held torque goes stale and the arm leaves the table;
// docs/performance.md, "Transport"): it is asserted when the run's own deadline figures say the
// loop kept its pace (no missed control period, at most 1 % late commands),
// and reported otherwise. Both runs must end cleanly, log every cycle and keep the controller
// alive.
TEST(Realtime, KeepsContact) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  for (const std::string command : {"riccati", "hold"}) {
    SCOPED_TRACE("controller.command = " + command);
    const RealtimeRun r = run_realtime("realtime_" + command, command == "hold" ? 44 : 53, command);
    ASSERT_EQ(r.plant_rc, 0) << read_file(r.out + "/plant.txt");
    EXPECT_EQ(r.controller_rc, std::optional<int>(0)) << read_file(r.out + "/controller.txt");
    ASSERT_EQ(r.t.size(), 5000u);
    EXPECT_EQ(json_number(r.summary, "controller_lost"), 0.0);
    const double commands = json_number(r.summary, "commands");  // deadlines.commands
    const double late = json_number(r.summary, "late_commands");
    const double missed = json_number(r.summary, "missed_periods");
    const double overruns = json_number(r.summary, "plant_overruns");
    EXPECT_GT(commands, 0.0) << r.summary;
    const auto [pressing, counted] = pressing_from_1_5_s(r);
    ASSERT_GT(counted, 0);
    // Plant overruns do not count against the pace: the simulation is fixed-step, so a late plant
    // cycle only gives the controller more wall time per simulated period.
    const bool kept_pace = missed == 0.0 && late <= 0.01 * commands;
    const std::string figures = fmt::format(
        "{}: pressing in {} of {} cycles from 1.5 s; {} commands, {} late, {} missed control "
        "periods, {} plant overruns: {}",
        command, pressing, counted, commands, late, missed, overruns,
        kept_pace ? "the loop kept its pace" : "the loop did not keep its pace");
    std::printf("[   INFO   ] %s\n", figures.c_str());
    ::testing::Test::RecordProperty("realtime_" + command, figures);
    if (command == "riccati" || kept_pace) {
      EXPECT_EQ(pressing, counted) << figures << "\n" << read_file(r.out + "/plant.txt");
    }
  }
}

// transport.controller_dispatch = "receive_thread" in realtime (not the default: docs/dds.md, "How
// the nodes wait"): the controller observes and plans inside the state reader's listener; the run
// ends cleanly and, with the Riccati command, keeps contact whatever the load.
TEST(Realtime, ControllerOnTheReceiveThreadRunsAndKeepsContact) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  const RealtimeRun r = run_realtime("realtime_receive_thread", 55, "riccati", "receive_thread");
  ASSERT_EQ(r.plant_rc, 0) << read_file(r.out + "/plant.txt");
  EXPECT_EQ(r.controller_rc, std::optional<int>(0)) << read_file(r.out + "/controller.txt");
  ASSERT_EQ(r.t.size(), 5000u);
  EXPECT_EQ(json_number(r.summary, "controller_lost"), 0.0);
  EXPECT_GT(json_number(r.summary, "commands"), 100.0) << r.summary;
  const auto [pressing, counted] = pressing_from_1_5_s(r);
  ASSERT_GT(counted, 0);
  EXPECT_EQ(pressing, counted) << read_file(r.out + "/plant.txt");
}

// Kills the controller once the plant has been commanded for a while, then checks that the plant
// went into safe mode within one timeout and that transport.log says so; the plant's exit code.
int killed_controller_run(const std::string& name, const std::string& mode, int domain,
                          const std::string& duration) {
  const std::string config = "configs/polishing_classical.toml";
  const std::string out = out_dir(name);
  const std::vector<std::string> sets = {"--set", "plant.duration=" + duration,
                                         "--set", "transport.domain=" + std::to_string(domain),
                                         "--set", "transport.timeout_ms=50"};
  auto controller = start("controller", config, mode, sets, out);
  EXPECT_TRUE(controller);
  if (!controller) return -1003;
  auto plant = start("plant", config, mode, sets, out);
  EXPECT_TRUE(plant);
  if (!plant) return -1004;
  // Kill the controller once the plant has been commanded for a while.
  EXPECT_TRUE(commanded(out)) << read_file(out + "/plant.txt");
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(controller->stop(SIGKILL), std::optional<int>(-SIGKILL));
  const std::optional<int> rc = plant->wait(60s);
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
  EXPECT_GE(trips.size(), 1u) << log;
  if (trips.empty()) return rc.value_or(-1005);
  const std::smatch& last = trips.back();
  const double age = std::stod(last[2]), timeout = std::stod(last[3]);
  EXPECT_DOUBLE_EQ(timeout, 50.0);
  // Tripped at the first plant cycle after the timeout (0.5 ms cycles, plus scheduling slack).
  EXPECT_GE(age, timeout);
  EXPECT_LE(age, timeout + 5.0) << log;
  // The trip is the kill, not the start: after the commands began, and in realtime (plant time
  // is wall time there) after the 500 ms of commands before the kill. Lockstep's plant time runs
  // at its own pace (slower than the wall in a sanitizer build), so only the order is checked.
  const std::regex resumed("t=([0-9.]+) info: watchdog: commands resumed");
  std::smatch first_command;
  const bool commanded_once = std::regex_search(log, first_command, resumed);
  EXPECT_TRUE(commanded_once) << log;
  if (!commanded_once) return rc.value_or(-1007);
  EXPECT_GT(std::stod(last[1]), std::stod(first_command[1])) << log;
  if (mode == "realtime") {
    EXPECT_GT(std::stod(last[1]), 0.5) << log;
  }
  EXPECT_NE(log.find("controller lost"), std::string::npos) << log;
  EXPECT_GE(json_number(read_file(out + "/summary.json"), "safe_mode_entries"), 1.0);
  return rc.value_or(-1006);
}

// Realtime goes on in safe mode to the configured duration, then exits 1: it applied the safe
// torque after commands had been accepted.
TEST(Realtime, KilledControllerPutsThePlantInSafeModeWithinOneTimeout) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  EXPECT_EQ(killed_controller_run("killed", "realtime", 45, "3.0"), 1)
      << read_file(std::string(FFMPC_TEST_OUT) + "/killed/plant.txt");
  const std::string summary = read_file(std::string(FFMPC_TEST_OUT) + "/killed/summary.json");
  EXPECT_GT(json_number(summary, "safe_mode_cycles_after_command"), 0.0) << summary;
}

// Lockstep, the plant stepping on the receive thread (the default): the state left unanswered is
// stepped in safe mode by the plant's main thread within one timeout; the run then ends when
// liveliness reports the controller lost, incomplete: exit 1, and the summary says so. Lockstep
// runs faster than real time, so the configured duration is long (the kill ends it early).
TEST(LockstepPlant, KilledControllerPutsThePlantInSafeModeWithinOneTimeout) {
  EXPECT_EQ(killed_controller_run("killed_lockstep", "lockstep", 59, "60.0"), 1)
      << read_file(std::string(FFMPC_TEST_OUT) + "/killed_lockstep/plant.txt");
  const std::string summary =
      read_file(std::string(FFMPC_TEST_OUT) + "/killed_lockstep/summary.json");
  EXPECT_EQ(json_number(summary, "completed"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "controller_lost"), 1.0) << summary;
}

// --- Realtime with the Riccati command, and its deadline figures ---------------------------------

TEST(Realtime, RiccatiCommandKeepsContactWithTheGainAppliedByThePlant) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot keep the 2 kHz loop's pace";
#endif
  const RealtimeRun r = run_realtime("realtime_riccati_gain", 46, "riccati");
  const std::string& out = r.out;
  ASSERT_EQ(r.plant_rc, 0) << read_file(out + "/plant.txt");
  EXPECT_EQ(r.controller_rc, std::optional<int>(0)) << read_file(out + "/controller.txt");
  EXPECT_NE(read_file(out + "/controller.txt").find("command riccati"), std::string::npos);
  ASSERT_EQ(r.t.size(), 5000u);
  const auto [pressing, counted] = pressing_from_1_5_s(r);
  EXPECT_GT(counted, 0);
  EXPECT_EQ(pressing, counted) << read_file(out + "/plant.txt");
  // Between two commands the plant applied tau* + K0 (x - x0*) to each new measurement: the
  // desired torque changes within a control period (a held command would repeat it 4 times).
  const auto tau = column(out + "/log.csv", "tau_des_1");
  int changed_within = 0, within = 0;
  for (std::size_t i = 3000; i + 1 < tau.size(); ++i) {
    ++within;
    changed_within += tau[i + 1] != tau[i] ? 1 : 0;
  }
  EXPECT_GT(changed_within, within * 9 / 10) << "the plant held the command";
  const std::string& summary = r.summary;
  EXPECT_EQ(json_number(summary, "controller_lost"), 0.0);
  EXPECT_GT(json_number(summary, "commands"), 500.0) << summary;  // deadlines.commands
  for (const char* key :
       {"late_commands", "missed_periods", "plant_overruns", "round_trip_p99_ms"}) {
    EXPECT_GE(json_number(summary, key), 0.0) << key;
  }
  EXPECT_NE(read_file(out + "/transport.log").find("deadlines: "), std::string::npos);
}

// --- Rejections through the real binaries
// ---------------------------------------------------------

using ffmpc::transport::Heartbeat;
using ffmpc::transport::JointCommand;
using ffmpc::transport::NodeRole;
using ffmpc::transport::NodeStatus;
using ffmpc::transport::Participant;
using ffmpc::transport::Reader;
using ffmpc::transport::RobotState;
using ffmpc::transport::TransportSettings;
using ffmpc::transport::Writer;

std::string prefix() {
  return "ffmpc_app_" + std::to_string(::getpid()) + "_";
}

TransportSettings settings_for(std::uint32_t domain, ffmpc::transport::Mode mode) {
  TransportSettings s;
  s.domain = domain;
  s.mode = mode;
  s.topic_prefix = prefix();
  return s;
}

std::vector<std::string> split_sets(std::uint32_t domain, const std::string& duration) {
  return {"--set", "plant.duration=" + duration,
          "--set", "transport.domain=" + std::to_string(domain),
          "--set", "transport.topic_prefix=\"" + prefix() + "\"",
          "--set", "transport.connect_timeout_s=20"};
}

// A fake side with raw writers and readers, which stamp nothing themselves.
struct FakeSide {
  std::optional<Participant> participant;
  std::optional<Writer<RobotState>> states;
  std::optional<Reader<JointCommand>> commands;
  std::optional<Writer<JointCommand>> command_writer;
  std::optional<Reader<RobotState>> state_reader;
  std::optional<Writer<Heartbeat>> heartbeat;
};

FakeSide fake_plant(const TransportSettings& s) {
  FakeSide f;
  auto p = Participant::create(s.domain);
  EXPECT_TRUE(p);
  f.participant.emplace(std::move(*p));
  auto w = Writer<RobotState>::create(*f.participant, ffmpc::transport::state_topic_name(s),
                                      ffmpc::transport::state_qos(s));
  auto r = Reader<JointCommand>::create(*f.participant, ffmpc::transport::command_topic_name(s),
                                        ffmpc::transport::command_qos(s));
  EXPECT_TRUE(w && r);
  f.states.emplace(std::move(*w));
  f.commands.emplace(std::move(*r));
  return f;
}

// Waits (30 s at most) until the controller says, in its heartbeat, that it matches our writer
// and reader both ways: only then is a first sample sure to reach it (volatile durability).
bool controller_matched(FakeSide& f, const TransportSettings& s) {
  auto r = Reader<Heartbeat>::create(*f.participant, ffmpc::transport::heartbeat_topic_name(s),
                                     ffmpc::transport::heartbeat_qos(s));
  EXPECT_TRUE(r);
  std::vector<Heartbeat> beats;
  return wait_until(
      [&] {
        EXPECT_TRUE(r->take(beats));
        for (const Heartbeat& b : beats) {
          if (b.role == NodeRole::controller && b.peer_matched) return true;
        }
        return false;
      },
      30s);
}

// The robot at q0 of the configs, at rest.
// State `seq` of a 2 kHz plant at rest, of a run of `run_cycles` states (0: open).
RobotState rest_state(std::uint64_t seq, std::uint64_t run_cycles = 0) {
  RobotState st;
  st.seq = seq;
  st.awaits_command = true;
  st.rate_hz = 2000.0;
  st.run_cycles = run_cycles;
  st.stamp_ns = static_cast<std::int64_t>(seq) * 500'000;
  st.q = Eigen::VectorXd(6);
  st.q << 0.0, 1.0471975511965976, 0.0, -1.1344640137963142, 0.2, 0.7853981633974483;
  st.v = Eigen::VectorXd::Zero(6);
  st.tau = Eigen::VectorXd::Zero(6);
  st.contact_force = Eigen::VectorXd::Zero(3);
  return st;
}

// Takes every command until `count` arrived or 30 s passed.
std::vector<JointCommand> take_commands(FakeSide& f, std::size_t count) {
  std::vector<JointCommand> all, got;
  wait_until(
      [&] {
        EXPECT_TRUE(f.commands->take(got));
        all.insert(all.end(), got.begin(), got.end());
        return all.size() >= count;
      },
      30s);
  return all;
}

bool all_finite(const JointCommand& c) {
  return c.tau_ff.allFinite() && c.gain.allFinite() && c.x_ref.allFinite();
}

TEST(AppRejections, ControllerRefusesNonFiniteStatesAndPublishesNoNonFiniteCommand) {
  const TransportSettings s = settings_for(47, ffmpc::transport::Mode::lockstep);
  const std::string out = out_dir("reject_nonfinite");
  FakeSide plant = fake_plant(s);
  // 10 plant cycles (run_cycles of the states): the controller ends after state seq 9.
  auto controller = start("controller", "configs/polishing_classical.toml", "lockstep",
                          split_sets(47, "0.005"), out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE(controller_matched(plant, s)) << read_file(out + "/controller.txt");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (std::uint64_t seq = 0; seq < 10; ++seq) {
    RobotState st = rest_state(seq, 10);
    if (seq == 2) st.v[3] = nan;
    if (seq == 5) st.q[1] = inf;
    if (seq == 7) st.contact_force[2] = -inf;
    ASSERT_TRUE(plant.states->write(st));
  }
  const auto commands = take_commands(plant, 7);
  EXPECT_EQ(controller->wait(30s), std::optional<int>(0)) << read_file(out + "/controller.txt");
  std::vector<std::uint64_t> answered;
  for (const JointCommand& c : commands) {
    answered.push_back(c.state_seq);
    EXPECT_TRUE(all_finite(c)) << "command answering state " << c.state_seq;
  }
  EXPECT_EQ(answered, (std::vector<std::uint64_t>{0, 1, 3, 4, 6, 8, 9}));
  const std::string text = read_file(out + "/controller.txt");
  EXPECT_NE(text.find("state seq 2 rejected: v has a non-finite value"), std::string::npos) << text;
  EXPECT_NE(text.find("state seq 5 rejected: q has a non-finite value"), std::string::npos) << text;
  EXPECT_NE(text.find("state seq 7 rejected: contact_force has a non-finite value"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("7 states accepted, 3 rejected, 0 ignored (a second writer's), 7 commands "
                      "published, 0 refused"),
            std::string::npos)
      << text;
}

TEST(AppRejections, RealtimeControllerRefusesStaleStates) {
#ifdef __SANITIZE_ADDRESS__
  GTEST_SKIP() << "real-time test: a sanitizer build cannot take the states within their age limit";
#endif
  const TransportSettings s = settings_for(48, ffmpc::transport::Mode::realtime);
  const std::string out = out_dir("reject_stale");
  FakeSide plant = fake_plant(s);
  std::vector<std::string> sets = split_sets(48, "0.01");
  sets.insert(sets.end(), {"--set", "transport.max_state_age_ms=100"});
  auto controller = start("controller", "configs/polishing_classical.toml", "realtime", sets, out);
  ASSERT_TRUE(controller);
  ASSERT_TRUE(controller_matched(plant, s)) << read_file(out + "/controller.txt");
  const auto wall_ns = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::system_clock::now().time_since_epoch())
        .count();
  };
  // State 0 was measured 1 s ago: stale. The controller must plan from state 1 instead.
  RobotState old = rest_state(0, 20);
  old.awaits_command = false;
  ASSERT_TRUE(plant.states->write_at(old, wall_ns() - 1'000'000'000));
  std::this_thread::sleep_for(50ms);
  // Then a plant at 2 kHz in its own time, each state written fresh, one at a time: the
  // controller takes 20 states (0.01 s) and ends.
  std::vector<JointCommand> commands, got;
  for (std::uint64_t seq = 1; seq < 20; ++seq) {
    RobotState st = rest_state(seq, 20);
    st.awaits_command = false;
    ASSERT_TRUE(plant.states->write(st));
    // Realtime is best-effort keep-last 1: give the controller time to take each (the first
    // waits for the offline solve).
    std::this_thread::sleep_for(seq == 1 ? 1500ms : 20ms);
    ASSERT_TRUE(plant.commands->take(got));
    commands.insert(commands.end(), got.begin(), got.end());
  }
  EXPECT_EQ(controller->wait(30s), std::optional<int>(0)) << read_file(out + "/controller.txt");
  ASSERT_TRUE(plant.commands->take(got));
  commands.insert(commands.end(), got.begin(), got.end());
  ASSERT_FALSE(commands.empty()) << read_file(out + "/controller.txt");
  for (const JointCommand& c : commands) {
    EXPECT_NE(c.state_seq, 0u) << "a command answered the stale state";
    EXPECT_TRUE(all_finite(c));
  }
  const std::string text = read_file(out + "/controller.txt");
  EXPECT_NE(text.find("state seq 0 rejected: stale, "), std::string::npos) << text;
  EXPECT_NE(text.find("ms old (limit 100.00 ms)"), std::string::npos) << text;
}

TEST(AppRejections, ControllerReportsAPlantOfAnotherProtocolVersionAndExits) {
  const TransportSettings s = settings_for(49, ffmpc::transport::Mode::lockstep);
  const std::string out = out_dir("version_controller");
  FakeSide plant = fake_plant(s);
  auto hb = Writer<Heartbeat>::create(*plant.participant, ffmpc::transport::heartbeat_topic_name(s),
                                      ffmpc::transport::heartbeat_qos(s));
  ASSERT_TRUE(hb);
  Heartbeat beat;
  beat.version = ffmpc::transport::kProtocolVersion + 1;
  beat.role = NodeRole::plant;
  beat.status = NodeStatus::starting;
  ASSERT_TRUE(hb->write(beat));  // transient-local: a late joiner gets it too
  auto controller =
      start("controller", "configs/polishing_classical.toml", "", split_sets(49, "1.0"), out);
  ASSERT_TRUE(controller);
  RobotState st = rest_state(0);
  st.version = ffmpc::transport::kProtocolVersion + 1;
  ASSERT_TRUE(wait_until([&] { return plant.states->matched_readers().value_or(0) == 1; }, 30s));
  ASSERT_TRUE(plant.states->write(st));
  EXPECT_EQ(controller->wait(30s), std::optional<int>(1)) << read_file(out + "/controller.txt");
  const std::string text = read_file(out + "/controller.txt");
  EXPECT_NE(text.find(fmt::format("protocol version mismatch: the plant speaks version {}, this "
                                  "controller version {} (interfaces/ffmpc.idl)",
                                  ffmpc::transport::kProtocolVersion + 1,
                                  ffmpc::transport::kProtocolVersion)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ended: protocol version mismatch"), std::string::npos) << text;
  std::vector<JointCommand> got;
  ASSERT_TRUE(plant.commands->take(got));
  EXPECT_TRUE(got.empty()) << "a command answered a state of another protocol version";
}

TEST(AppRejections, PlantReportsAnOlderControllerAndExits) {
  const TransportSettings s = settings_for(50, ffmpc::transport::Mode::lockstep);
  const std::string out = out_dir("version_plant");
  FakeSide controller;
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  controller.participant.emplace(std::move(*p));
  auto cw =
      Writer<JointCommand>::create(*controller.participant, ffmpc::transport::command_topic_name(s),
                                   ffmpc::transport::command_qos(s));
  auto sr =
      Reader<RobotState>::create(*controller.participant, ffmpc::transport::state_topic_name(s),
                                 ffmpc::transport::state_qos(s));
  auto hb =
      Writer<Heartbeat>::create(*controller.participant, ffmpc::transport::heartbeat_topic_name(s),
                                ffmpc::transport::heartbeat_qos(s));
  ASSERT_TRUE(cw && sr && hb);
  // A controller of the previous protocol version: Heartbeat's type is the same in every version,
  // so this is what a real one publishes.
  Heartbeat beat;
  beat.version = ffmpc::transport::kProtocolVersion - 1;
  beat.role = NodeRole::controller;
  beat.status = NodeStatus::running;
  beat.peer_matched = true;
  ASSERT_TRUE(hb->write(beat));
  auto plant = start("plant", "configs/polishing_classical.toml", "", split_sets(50, "1.0"), out);
  ASSERT_TRUE(plant);
  EXPECT_EQ(plant->wait(30s), std::optional<int>(1)) << read_file(out + "/plant.txt");
  const std::string text = read_file(out + "/plant.txt");
  EXPECT_NE(text.find(fmt::format("protocol version mismatch: the controller speaks version {}, "
                                  "this plant version {} (interfaces/ffmpc.idl)",
                                  ffmpc::transport::kProtocolVersion - 1,
                                  ffmpc::transport::kProtocolVersion)),
            std::string::npos)
      << text;
  std::vector<RobotState> states;
  ASSERT_TRUE(sr->take(states));
  EXPECT_TRUE(states.empty()) << "the plant ran against a controller of another version";
}

// --- The death of either side, and SIGINT
// -----------------------------------------------------------

// Either side started alone waits connect_timeout_s for the other, then exits 1 naming the
// domain and the command to start.
TEST(AppPeers, ASideWithoutItsPeerSaysWhatToStartAndExitsOne) {
  const std::string config = "configs/polishing_classical.toml";
  const std::string out = out_dir("no_peer");
  std::vector<std::string> sets = split_sets(40, "1.0");
  sets.insert(sets.end(), {"--set", "transport.connect_timeout_s=0.3"});
  for (const auto& [side, peer] : {std::pair{"controller", "plant"}, {"plant", "controller"}}) {
    const auto begin = std::chrono::steady_clock::now();
    EXPECT_EQ(run_to_end(side_args(side, config, "lockstep", sets, out), out + "/alone.txt"), 1)
        << side;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    const std::string text = read_file(out + "/alone.txt");
    EXPECT_NE(text.find(fmt::format("no {} on DDS domain 40 within 0.3 s (start `ffmpc {}` with "
                                    "the same config)",
                                    peer, peer)),
              std::string::npos)
        << text;
    EXPECT_LT(seconds, 20.0) << side << " waited for its connect timeout only";
  }
}

TEST(AppPeers, KilledPlantEndsTheControllerWithExitOne) {
  const std::string config = "configs/polishing_classical.toml";
  const std::string out = out_dir("killed_plant");
  std::vector<std::string> sets = split_sets(51, "30.0");
  sets.insert(sets.end(), {"--set", "transport.liveliness_ms=300"});
  auto controller = start("controller", config, "lockstep", sets, out);
  ASSERT_TRUE(controller);
  auto plant = start("plant", config, "lockstep", sets, out);
  ASSERT_TRUE(plant);
  ASSERT_TRUE(commanded(out)) << read_file(out + "/plant.txt");
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(plant->stop(SIGKILL), std::optional<int>(-SIGKILL));
  const auto killed = std::chrono::steady_clock::now();
  EXPECT_EQ(controller->wait(20s), std::optional<int>(1)) << read_file(out + "/controller.txt");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count();
  const std::string text = read_file(out + "/controller.txt");
  EXPECT_NE(text.find("plant lost: its state writer's liveliness lease (300 ms) expired"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("ended: the plant was lost after state seq"), std::string::npos) << text;
  EXPECT_LT(seconds, 10.0) << "noticed through the 300 ms lease, not a 5 s silence";
}

// The log's rows up to the stop, complete, and a summary that says the run was interrupted.
void expect_interrupted_run(const std::string& out) {
  const std::string summary = read_file(out + "/summary.json");
  ASSERT_FALSE(summary.empty()) << "no summary.json";
  EXPECT_EQ(json_number(summary, "completed"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "interrupted"), 1.0) << summary;
  const double t_end = json_number(summary, "t_end_s");
  const double cycles = json_number(summary, "plant_cycles");
  EXPECT_GT(t_end, 0.0);
  EXPECT_LT(t_end, json_number(summary, "duration_s"));
  const auto rows = lines(out + "/log.csv");
  ASSERT_GE(rows.size(), 2u);
  const auto fields = [](const std::string& l) { return std::count(l.begin(), l.end(), ',') + 1; };
  const auto width = fields(rows[0]);
  for (std::size_t r = 1; r < rows.size(); ++r) {
    ASSERT_EQ(fields(rows[r]), width) << "row " << r << " is incomplete: " << rows[r];
  }
  EXPECT_EQ(static_cast<double>(rows.size() - 1), cycles);
  const auto t = column(out + "/log.csv", "t");
  ASSERT_FALSE(t.empty());
  EXPECT_NEAR(t.back(), t_end, 1e-9);
}

TEST(AppPeers, SigintEndsThePlantWithAFlushedLogAndASummary) {
  const std::string config = "configs/polishing_classical.toml";
  const std::string out = out_dir("sigint_plant");
  const std::vector<std::string> sets = split_sets(52, "30.0");
  auto controller = start("controller", config, "lockstep", sets, out);
  ASSERT_TRUE(controller);
  auto plant = start("plant", config, "lockstep", sets, out);
  ASSERT_TRUE(plant);
  ASSERT_TRUE(commanded(out)) << read_file(out + "/plant.txt");
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(plant->stop(SIGINT, 30s), std::optional<int>(1)) << read_file(out + "/plant.txt");
  EXPECT_NE(read_file(out + "/plant.txt").find("interrupted at t = "), std::string::npos);
  expect_interrupted_run(out);
  // The controller sees the plant stop (its heartbeat) and ends normally.
  EXPECT_EQ(controller->wait(20s), std::optional<int>(0)) << read_file(out + "/controller.txt");
  EXPECT_NE(read_file(out + "/controller.txt").find("ended: the plant stopped"), std::string::npos)
      << read_file(out + "/controller.txt");
}

// --- The plant's safety layer against a controller of its own
// -------------------------------------

// The iiwa's effort limits (robots/iiwa14_ft_shell.urdf, A7 locked).
Eigen::VectorXd effort_limits() {
  Eigen::VectorXd limit(6);
  limit << 320, 320, 176, 176, 110, 40;
  return limit;
}

// Plays the controller of `ffmpc plant` (lockstep): heartbeats as a matched controller and
// answers every state with tau_ff = law(state seq) and no feedback, until `stop`; a state whose
// law is empty goes unanswered.
void scripted_controller(const TransportSettings& s,
                         const std::function<Eigen::VectorXd(std::uint64_t)>& law,
                         const std::atomic<bool>& stop) {
  auto p = Participant::create(s.domain);
  ASSERT_TRUE(p);
  auto cw = Writer<JointCommand>::create(*p, ffmpc::transport::command_topic_name(s),
                                         ffmpc::transport::command_qos(s));
  auto sr = Reader<RobotState>::create(*p, ffmpc::transport::state_topic_name(s),
                                       ffmpc::transport::state_qos(s));
  auto hb = Writer<Heartbeat>::create(*p, ffmpc::transport::heartbeat_topic_name(s),
                                      ffmpc::transport::heartbeat_qos(s));
  ASSERT_TRUE(cw && sr && hb);
  Heartbeat beat;
  beat.role = NodeRole::controller;
  beat.status = NodeStatus::running;
  beat.peer_matched = true;
  std::vector<RobotState> states;
  JointCommand c;
  c.feedback = ffmpc::transport::FeedbackState::none;
  auto next_beat = std::chrono::steady_clock::now();
  while (!stop.load()) {
    if (std::chrono::steady_clock::now() >= next_beat) {
      ++beat.seq;
      ASSERT_TRUE(hb->write(beat));
      next_beat += 20ms;
    }
    ASSERT_TRUE(sr->take(states));
    for (const RobotState& st : states) {
      c.state_seq = st.seq;
      c.tau_ff = law(st.seq);
      if (c.tau_ff.size() == 0) continue;
      ASSERT_TRUE(cw->write(c));
      ++c.seq;
    }
    std::this_thread::sleep_for(100us);
  }
}

// `ffmpc plant` (lockstep, 0.5 s) against scripted_controller(law): the plant's exit code; its
// log.csv is in OUT.
int plant_against(std::uint32_t domain, const std::string& out,
                  const std::function<Eigen::VectorXd(std::uint64_t)>& law) {
  const TransportSettings s = settings_for(domain, ffmpc::transport::Mode::lockstep);
  std::atomic<bool> stop = false;
  std::thread controller([&] { scripted_controller(s, law, stop); });
  const int rc =
      run_plant("configs/polishing_classical.toml", "lockstep", split_sets(domain, "0.5"), out);
  stop = true;
  controller.join();
  return rc;
}

// The largest |tau_meas_i| / limit_i over the rows of a log.csv, and the largest
// |tau_requested_i| / limit_i.
std::pair<double, double> worst_torque_ratios(const std::string& log) {
  const Eigen::VectorXd limit = effort_limits();
  double applied = 0.0, requested = 0.0;
  for (int i = 0; i < 6; ++i) {
    const std::vector<double> meas = column(log, "tau_meas_" + std::to_string(i));
    const std::vector<double> req = column(log, "tau_requested_" + std::to_string(i));
    EXPECT_EQ(meas.size(), 1000u) << log;
    for (const double x : meas) applied = std::max(applied, std::abs(x) / limit[i]);
    for (const double x : req) requested = std::max(requested, std::abs(x) / limit[i]);
  }
  return {applied, requested};
}

// 10x the limits from the first state on: every command is rejected, the plant holds itself with
// its safe torque and never applies more than the limits; no command accepted: exit 1. Five
// states go unanswered (and on a loaded machine a few more may time out): their cycles get the
// watchdog's safe torque, which the plant applies as its own, not as an accepted command.
TEST(PlantSafety, TenTimesTheLimitsOverDdsAreRejectedAndNeverApplied) {
  const std::string out = out_dir("safety_ten_times");
  const int rc = plant_against(60, out, [](std::uint64_t seq) -> Eigen::VectorXd {
    if (seq >= 100 && seq < 105) return {};
    return 10.0 * effort_limits();
  });
  EXPECT_EQ(rc, 1) << read_file(out + "/plant.txt");
  const auto [applied, requested] = worst_torque_ratios(out + "/log.csv");
  EXPECT_LE(applied, 1.0);
  const std::string summary = read_file(out + "/summary.json");
  EXPECT_GE(json_number(summary, "unanswered_states"), 5.0) << summary;
  EXPECT_EQ(json_number(summary, "rejected_commands") + json_number(summary, "unanswered_states"),
            1000.0)
      << summary;
  EXPECT_EQ(json_number(summary, "command_accepted"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "ok"), 0.0) << summary;
  EXPECT_NE(read_file(out + "/plant.txt").find("command rejected: joint A1 asks 3200 N·m"),
            std::string::npos)
      << read_file(out + "/plant.txt");
}

// A 5 Hz square wave at the limits: the PID's overshoot and the bias (a up to 1.2) ask for more,
// the plant applies at most the limits in every row.
TEST(PlantSafety, ASquareWaveAtTheLimitsOverDdsIsClampedInEveryRow) {
  const std::string out = out_dir("safety_square");
  const int rc = plant_against(61, out, [](std::uint64_t seq) -> Eigen::VectorXd {
    return ((seq / 200) % 2 == 0 ? 1.0 : -1.0) * effort_limits();
  });
  const auto [applied, requested] = worst_torque_ratios(out + "/log.csv");
  EXPECT_LE(applied, 1.0);
  EXPECT_GT(requested, 1.0) << "the clamp had nothing to do: the test checks nothing";
  const std::string summary = read_file(out + "/summary.json");
  EXPECT_GT(json_number(summary, "clamped_cycles"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "rejected_commands"), 0.0) << summary;
  // Full torque flings the arm past a joint limit: safe mode after commands were accepted.
  EXPECT_EQ(rc, 1) << read_file(out + "/plant.txt");
}

// --- One writer per topic (docs/protocol.md, "Safety") ----------------------------------------

// `ffmpc controller` and `ffmpc plant` (lockstep, classical, 1.5 s) while a second participant, of
// this process, writes one otherwise valid `sample` with seq 2^64-1 once the plant is commanded.
// With one sequence state for all writers it would be accepted, and every genuine sample after it
// rejected ("seq does not increase"): the run locked out.
struct InjectedRun {
  std::string out;
  int plant_rc = -1000;
  std::optional<int> controller_rc;
};

template <class Msg>
InjectedRun run_with_injected(const std::string& name, std::uint32_t domain, const Msg& sample) {
  constexpr bool kState = std::is_same_v<Msg, RobotState>;
  const TransportSettings s = settings_for(domain, ffmpc::transport::Mode::lockstep);
  InjectedRun r;
  r.out = out_dir(name);
  auto p = Participant::create(s.domain);
  EXPECT_TRUE(p);
  if (!p) return r;
  auto w = Writer<Msg>::create(
      *p, kState ? ffmpc::transport::state_topic_name(s) : ffmpc::transport::command_topic_name(s),
      kState ? ffmpc::transport::state_writer_qos(s) : ffmpc::transport::command_writer_qos(s));
  EXPECT_TRUE(w);
  if (!w) return r;
  const std::string config = "configs/polishing_classical.toml";
  std::vector<std::string> sets = split_sets(domain, "1.5");
  // Generous, as in Lockstep.TwoProcessRunEqualsTheInProcessRun: no safe mode from a slow solve.
  sets.insert(sets.end(), {"--set", "transport.timeout_ms=5000"});
  auto controller = start("controller", config, "lockstep", sets, r.out);
  EXPECT_TRUE(controller);
  if (!controller) return r;
  auto plant = start("plant", config, "lockstep", sets, r.out);
  EXPECT_TRUE(plant);
  if (!plant) return r;
  EXPECT_TRUE(commanded(r.out)) << read_file(r.out + "/plant.txt");
  // Matched (volatile durability: a sample written before is lost), then the one sample.
  EXPECT_TRUE(wait_until(
      [&] {
        auto m = w->matched_readers();
        return m && *m > 0;
      },
      30s));
  EXPECT_TRUE(w->write(sample));
  r.plant_rc = plant->wait(120s).value_or(-1001);
  r.controller_rc = controller->wait(30s);
  return r;
}

// The genuine run went on to its end: both sides exit 0, the plant accepted every command the
// controller published, rejected none and never stepped in safe mode, and logged every cycle.
void expect_genuine_run_complete(const InjectedRun& r) {
  const std::string plant = read_file(r.out + "/plant.txt");
  const std::string controller = read_file(r.out + "/controller.txt");
  EXPECT_EQ(r.plant_rc, 0) << plant;
  EXPECT_EQ(r.controller_rc, std::optional<int>(0)) << controller;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(controller, m, std::regex("([0-9]+) commands published")))
      << controller;
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_GT(std::stod(m[1]), 0.0);
  EXPECT_EQ(json_number(summary, "commands_accepted"), std::stod(m[1])) << summary;
  EXPECT_EQ(json_number(summary, "commands_rejected"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "safe_mode_cycles"), 0.0) << summary;
  EXPECT_EQ(json_number(summary, "completed"), 1.0) << summary;
  EXPECT_EQ(json_number(summary, "plant_cycles"), 3000.0) << summary;
  EXPECT_EQ(column(r.out + "/log.csv", "t").size(), 3000u);
}

// The plant's time of the first transport.log line matching `re`, or -1.
double plant_time_of(const std::string& out, const std::string& re) {
  const std::string log = read_file(out + "/transport.log");
  std::smatch m;
  if (!std::regex_search(log, m, std::regex("t=([0-9.]+) " + re))) return -1.0;
  return std::stod(m[1]);
}

constexpr std::uint64_t kMaxSeq = std::numeric_limits<std::uint64_t>::max();

// (a) A second controller-side writer's command is logged and ignored by the plant; the genuine
// commands after it are applied to the end.
TEST(OneWriter, AnInjectedCommandIsIgnoredAndTheGenuineControllerKeepsDrivingThePlant) {
  JointCommand c;
  c.seq = kMaxSeq;
  c.state_seq = 0;  // a published state: nothing but the writer tells it from a genuine answer
  c.tau_ff = Eigen::VectorXd::Zero(6);
  const InjectedRun r = run_with_injected("one_writer_command", 72, c);
  expect_genuine_run_complete(r);
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_EQ(json_number(summary, "commands_ignored"), 1.0) << summary;
  // Ignored while the run had most of its cycles to go.
  const double t = plant_time_of(r.out,
                                 "warning: command seq 18446744073709551615 from a second "
                                 "writer \\(0x[0-9a-f]+\\) ignored");
  EXPECT_GE(t, 0.0) << read_file(r.out + "/transport.log");
  EXPECT_LT(t, 1.0) << read_file(r.out + "/transport.log");
}

// (c) The same on the state topic: a second plant-side writer's state is logged and ignored by
// the controller, which goes on answering the genuine plant.
TEST(OneWriter, AnInjectedStateIsIgnoredAndTheControllerKeepsAnsweringTheGenuinePlant) {
  const InjectedRun r = run_with_injected("one_writer_state", 73, rest_state(kMaxSeq, 3000));
  expect_genuine_run_complete(r);
  const std::string controller = read_file(r.out + "/controller.txt");
  EXPECT_NE(controller.find("state seq 18446744073709551615 from a second writer"),
            std::string::npos)
      << controller;
  EXPECT_NE(controller.find(", 0 rejected, 1 ignored (a second writer's)"), std::string::npos)
      << controller;
  EXPECT_EQ(json_number(read_file(r.out + "/summary.json"), "commands_ignored"), 0.0);
}

// --- A rogue publisher of commands and DDS Security (docs/protocol.md, "Security") -------------

// Who publishes the rogue commands: a participant without credentials; one with the `rogue`
// identity (its certificate is the CA's, its permissions grant no command writer), whose Cyclone
// checks its own permissions; or the same identity on a stack that skips that check, made here
// with a governance that leaves writes unchecked, signed by the same test CA.
enum class Rogue { no_credentials, not_permitted, unchecked_stack };

struct RogueRun : InjectedRun {
  std::string writer_error;   // why the rogue could not create its command writer, or empty
  long written = 0;           // rogue commands written
  std::uint32_t matched = 0;  // the most plant readers the rogue's command writer matched
  long states_seen = 0;       // states the rogue's own reader received
};

// The rogue identity's files, with the governance of a stack that does not check its own writes
// for `Rogue::unchecked_stack`.
std::optional<ffmpc::transport::SecurityFiles> rogue_files(Rogue rogue) {
  if (rogue == Rogue::no_credentials) return std::nullopt;
  auto files = ffmpc::transport::security_files_in(security_keys().dir, "rogue");
  if (rogue == Rogue::unchecked_stack) {
    const std::filesystem::path dir = security_keys().dir;
    files.governance = dir / "governance_unchecked_writes.p7s";
    const std::string sign = fmt::format(
        "sed 's|<enable_write_access_control>true|<enable_write_access_control>false|' "
        "'{0}/governance.xml' > '{0}/governance_unchecked_writes.xml' && openssl smime -sign -in "
        "'{0}/governance_unchecked_writes.xml' -text -out '{1}' -signer '{0}/ca.pem' -inkey "
        "'{0}/ca.key'",
        dir.string(), files.governance.string());
    EXPECT_EQ(run_to_end({"/bin/sh", "-c", sign}, dir.string() + "/unchecked.txt"), 0);
  }
  return files;
}

// `ffmpc controller` and `ffmpc plant` (lockstep, classical, 1.5 s; with transport.security when
// `secure`) while a rogue participant of this process, from the moment the plant is commanded to
// its end, writes a command every 5 ms (seq from 10^6, answering state 0, zero torque) and reads
// the states.
RogueRun run_with_rogue(const std::string& name, std::uint32_t domain, bool secure, Rogue rogue) {
  const TransportSettings s = settings_for(domain, ffmpc::transport::Mode::lockstep);
  RogueRun r;
  r.out = out_dir(name);
  std::optional<ffmpc::transport::Qos> qos;
  if (const auto files = rogue_files(rogue)) {
    auto q = ffmpc::transport::security_qos(*files);
    EXPECT_TRUE(q) << q.error().message();
    if (!q) return r;
    qos.emplace(std::move(*q));
  }
  auto p = Participant::create(s.domain, qos ? &*qos : nullptr);
  EXPECT_TRUE(p) << p.error().message();
  if (!p) return r;
  auto states = Reader<RobotState>::create(*p, ffmpc::transport::state_topic_name(s),
                                           ffmpc::transport::state_qos(s));
  EXPECT_TRUE(states) << states.error().message();
  if (!states) return r;
  auto w = Writer<JointCommand>::create(*p, ffmpc::transport::command_topic_name(s),
                                        ffmpc::transport::command_writer_qos(s));
  if (!w) r.writer_error = w.error().message();

  const std::string config = "configs/polishing_classical.toml";
  std::vector<std::string> sets = split_sets(domain, "1.5");
  // Generous, as in Lockstep.TwoProcessRunEqualsTheInProcessRun: no safe mode from a slow solve.
  sets.insert(sets.end(), {"--set", "transport.timeout_ms=5000"});
  auto controller =
      start("controller", config, "lockstep", with_identity(sets, secure, "controller"), r.out);
  EXPECT_TRUE(controller);
  if (!controller) return r;
  auto plant = start("plant", config, "lockstep", with_identity(sets, secure, "plant"), r.out);
  EXPECT_TRUE(plant);
  if (!plant) return r;
  EXPECT_TRUE(commanded(r.out)) << read_file(r.out + "/plant.txt");
  std::atomic<bool> stop = false;
  std::thread publisher([&] {
    JointCommand c;
    c.seq = 1'000'000;
    c.state_seq = 0;
    c.tau_ff = Eigen::VectorXd::Zero(6);
    std::vector<RobotState> seen;
    while (!stop.load()) {
      if (w) {
        if (w->write(c)) ++r.written;
        ++c.seq;
        if (auto m = w->matched_readers()) r.matched = std::max(r.matched, *m);
      }
      if (auto n = states->take(seen)) r.states_seen += static_cast<long>(*n);
      std::this_thread::sleep_for(5ms);
    }
  });
  r.plant_rc = plant->wait(120s).value_or(-1001);
  stop = true;
  publisher.join();
  r.controller_rc = controller->wait(30s);
  return r;
}

// The check that can fail: without security, the rogue's commands reach the plant (which ignores
// them only because it follows the genuine controller's writer, docs/protocol.md "One writer per
// topic").
TEST(Security, WithoutItARoguePublisherReachesThePlant) {
  const RogueRun r = run_with_rogue("rogue_insecure", 75, false, Rogue::no_credentials);
  expect_genuine_run_complete(r);
  EXPECT_GT(r.written, 0);
  EXPECT_GT(r.matched, 0u);
  EXPECT_GT(r.states_seen, 0);
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_GT(json_number(summary, "commands_ignored"), 0.0) << summary;
}

// (b) A participant without credentials: never matched, nothing reaches the plant, and it reads
// no state either.
TEST(Security, AParticipantWithoutCredentialsNeverReachesThePlant) {
  if (security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  const RogueRun r = run_with_rogue("rogue_no_credentials", 76, true, Rogue::no_credentials);
  expect_genuine_run_complete(r);
  EXPECT_GT(r.written, 0);
  EXPECT_EQ(r.matched, 0u);
  EXPECT_EQ(r.states_seen, 0);
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_EQ(json_number(summary, "commands_ignored"), 0.0) << summary;
}

// (c) An authenticated identity whose permissions grant no command writer: its own Cyclone
// refuses the writer, naming security, while it is admitted to read the states.
TEST(Security, AnIdentityNotPermittedToWriteCommandsCannotPublishThem) {
  if (security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  const RogueRun r = run_with_rogue("rogue_not_permitted", 78, true, Rogue::not_permitted);
  expect_genuine_run_complete(r);
  EXPECT_NE(r.writer_error.find("Not Allowed By Security"), std::string::npos) << r.writer_error;
  EXPECT_EQ(r.written, 0);
  EXPECT_GT(r.states_seen, 0);
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_EQ(json_number(summary, "commands_ignored"), 0.0) << summary;
}

// (c) The same identity on a stack that skips its own check writes its commands, and the plant
// does not match it (its governance requires checked writes: the endpoints' security attributes
// differ, which the plant logs).
TEST(Security, AStackThatSkipsItsOwnPermissionCheckIsNotMatchedByThePlant) {
  if (security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  const RogueRun r = run_with_rogue("rogue_unchecked", 79, true, Rogue::unchecked_stack);
  expect_genuine_run_complete(r);
  EXPECT_TRUE(r.writer_error.empty()) << r.writer_error;
  EXPECT_GT(r.written, 0);
  EXPECT_EQ(r.matched, 0u);
  const std::string summary = read_file(r.out + "/summary.json");
  EXPECT_EQ(json_number(summary, "commands_ignored"), 0.0) << summary;
  EXPECT_NE(read_file(r.out + "/plant.txt").find("Cyclone DDS: match_remote_writer"),
            std::string::npos)
      << read_file(r.out + "/plant.txt");
}

// A plant of another CA: the handshake fails, the side that sees it logs Cyclone's reason, and
// both end after their connect timeout, the note saying a peer refused by security is never
// matched.
TEST(Security, APeerOfAnotherCaIsReportedAndNeverMatched) {
  if (security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  if (other_ca_keys().dir.empty()) GTEST_SKIP() << other_ca_keys().why;
  const std::string out = out_dir("security_other_ca");
  const std::string config = "configs/polishing_classical.toml";
  std::vector<std::string> sets = split_sets(80, "0.5");
  sets.insert(sets.end(), {"--set", "transport.connect_timeout_s=3"});
  auto controller =
      start("controller", config, "lockstep", with_identity(sets, true, "controller"), out);
  ASSERT_TRUE(controller);
  EXPECT_EQ(run_plant(config, "lockstep", with_identity(sets, true, "plant", other_ca_keys()), out),
            1);
  EXPECT_EQ(controller->wait(30s), std::optional<int>(1));
  const std::string both = read_file(out + "/plant.txt") + read_file(out + "/controller.txt");
  EXPECT_NE(both.find("Cyclone DDS: "), std::string::npos) << both;
  EXPECT_NE(both.find("handshake"), std::string::npos) << both;
  EXPECT_NE(read_file(out + "/plant.txt")
                .find("with DDS Security on, a peer without credentials, with a certificate of "
                      "another CA"),
            std::string::npos)
      << read_file(out + "/plant.txt");
}

// A permissions document of another identity: the participant is not created, and `ffmpc plant`
// exits 1 at once with Cyclone's reason.
TEST(Security, APermissionsDocumentOfAnotherIdentityStopsTheNodeWithCyclonesReason) {
  if (security_keys().dir.empty()) GTEST_SKIP() << security_keys().why;
  const std::string out = out_dir("security_other_permissions");
  std::vector<std::string> sets = with_identity(split_sets(81, "0.5"), true, "plant");
  sets.insert(
      sets.end(),
      {"--set", fmt::format("transport.security.permissions=\"{}\"",
                            (security_keys().dir / "permissions_controller.p7s").string())});
  EXPECT_EQ(run_plant("configs/polishing_classical.toml", "lockstep", sets, out), 1);
  const std::string plant = read_file(out + "/plant.txt");
  EXPECT_NE(plant.find("cannot create a DDS participant in domain 81"), std::string::npos) << plant;
  EXPECT_NE(plant.find("with DDS Security (transport.security): Error occurred while validating "
                       "local permissions: Subject name is invalid"),
            std::string::npos)
      << plant;
}

}  // namespace
