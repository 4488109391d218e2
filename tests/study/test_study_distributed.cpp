// A study in pieces, as on a cluster: `ffmpc study --plan`, `--shard I/N`, `--merge` and
// `--resume` on one planned folder give the tables of a one-machine run of the same study, byte
// for byte; a study killed with SIGKILL mid-way and resumed too. A missing run is listed by
// --merge, and bad input (a shard spec, a folder that is no plan, a plan or config copy edited
// by hand, a run folder of another study) is refused naming what is wrong.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/json.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_directory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / (name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// A study of 4 short runs of the force-feedback config (2 seeds x with, without the PID) in
// `dir`: study.toml beside tiny.toml (its URDF and its Cyclone config made absolute).
fs::path write_study(const fs::path& dir) {
  std::string config = slurp("configs/polishing_force_feedback.toml");
  const std::string from = "\"../robots/";
  const std::size_t at = config.find(from);
  EXPECT_NE(at, std::string::npos);
  config.replace(at, from.size(), "\"" + fs::absolute("robots").string() + "/");
  const std::string cyclone = "\"cyclonedds/";
  const std::size_t c = config.find(cyclone);
  EXPECT_NE(c, std::string::npos);
  config.replace(c, cyclone.size(), "\"" + fs::absolute("configs/cyclonedds").string() + "/");
  std::ofstream(dir / "tiny.toml") << config;
  std::ofstream(dir / "study.toml") << "[study]\nconfigs = [\"tiny.toml\"]\npid = [true, false]\n"
                                       "seeds = [19, 71]\ntilts_deg = [2.0]\n"
                                       "set = [\"plant.duration=3.05\"]\n";
  return dir / "study.toml";
}

struct Exit {
  int code = -1;
  std::string output;  // stdout and stderr
};

// `ffmpc <args>`, its exit code and output.
Exit ffmpc(const fs::path& dir, const std::string& args) {
  const fs::path output = dir / "output.txt";
  const std::string cmd =
      std::string(FFMPC_BINARY) + " " + args + " > " + output.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(output)};
}

std::size_t summaries(const fs::path& runs) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runs, ec)) {
    n += fs::exists(entry.path() / "summary.json") ? 1 : 0;
  }
  return n;
}

TEST(StudyDistributed, KilledAndResumedOrShardedAndMergedGivesTheTablesOfOneRun) {
  const fs::path dir = fresh_directory("ffmpc-test-study-distributed");
  const fs::path study = write_study(dir);
  const std::string config = study.string();

  // The reference: a one-machine run.
  const Exit whole = ffmpc(dir, "study " + config + " --out " + (dir / "whole").string());
  ASSERT_EQ(whole.code, 0) << whole.output;
  const std::string tables = slurp(dir / "whole" / "tables.md");
  ASSERT_NE(tables.find("| runs (failed) | 2 (0) |"), std::string::npos) << tables;

  // Killed with SIGKILL once its first run has its summary, then resumed: only the runs without
  // a summary run again.
  const fs::path killed = dir / "killed";
  auto child = ffmpc::test::ChildProcess::spawn(
      {FFMPC_BINARY, "study", config, "--out", killed.string(), "--threads", "1"},
      (dir / "killed.txt").string());
  ASSERT_TRUE(child);
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  while (summaries(killed / "runs") < 1 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(child->stop(SIGKILL), std::optional<int>(-SIGKILL)) << slurp(dir / "killed.txt");
  const std::size_t done = summaries(killed / "runs");
  ASSERT_GE(done, 1U);
  ASSERT_LT(done, 4U) << "the study ended before it was killed";
  EXPECT_FALSE(fs::exists(killed / "tables.md"));
  const Exit resumed = ffmpc(dir, "study --resume " + killed.string());
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find(std::to_string(4 - done) + " of 4 runs to run again"),
            std::string::npos)
      << resumed.output;
  EXPECT_EQ(slurp(killed / "tables.md"), tables);

  // Planned, then two shards and a merge; merged after one shard only, the missing runs are
  // listed and the merge fails.
  const fs::path planned = dir / "planned";
  const Exit plan = ffmpc(dir, "study " + config + " --plan " + planned.string());
  ASSERT_EQ(plan.code, 0) << plan.output;
  EXPECT_FALSE(fs::exists(planned / "study.json"));
  EXPECT_EQ(summaries(planned / "runs"), 0U);
  const Exit first = ffmpc(dir, "study --shard 0/2 " + planned.string());
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_EQ(summaries(planned / "runs"), 2U);
  const Exit partial = ffmpc(dir, "study --merge " + planned.string());
  EXPECT_EQ(partial.code, 1) << partial.output;
  const std::string missing =
      "tiny-nopid-s71-t+2: not run: no summary.json in runs/tiny-nopid-s71-t+2";
  EXPECT_NE(partial.output.find("failed: " + missing), std::string::npos) << partial.output;
  EXPECT_NE(slurp(planned / "tables.md").find("## Failed runs\n\n- tiny-pid-s71-t+2: not run"),
            std::string::npos)
      << slurp(planned / "tables.md");
  EXPECT_NE(slurp(planned / "tables.md").find("- " + missing), std::string::npos);
  const Exit second = ffmpc(dir, "study --shard 1/2 " + planned.string());
  ASSERT_EQ(second.code, 0) << second.output;
  const Exit merged = ffmpc(dir, "study --merge " + planned.string());
  ASSERT_EQ(merged.code, 0) << merged.output;
  EXPECT_EQ(slurp(planned / "tables.md"), tables);

  // One run by the command line commands.txt gives for it.
  const std::string commands = slurp(planned / "commands.txt");
  EXPECT_NE(commands.find(std::string(FFMPC_BINARY) + " study --run tiny-pid-s19-t+2 " +
                          fs::absolute(planned).string() + "\n"),
            std::string::npos)
      << commands;
  fs::remove_all(dir);
}

TEST(StudyDistributed, BadInputIsRefusedNamingWhatIsWrong) {
  const fs::path dir = fresh_directory("ffmpc-test-study-distributed-bad");
  const std::string config = write_study(dir).string();
  const fs::path planned = dir / "planned";
  ASSERT_EQ(ffmpc(dir, "study " + config + " --plan " + planned.string()).code, 0);
  const auto refused = [&](const std::string& args, const std::string& message) {
    const Exit e = ffmpc(dir, args);
    EXPECT_EQ(e.code, 2) << args << "\n" << e.output;
    EXPECT_NE(e.output.find(message), std::string::npos) << args << "\n" << e.output;
  };
  refused("study --shard 3/3 " + planned.string(),
          "--shard '3/3': I must be below N: the shards are 0/3 to 2/3");
  refused("study --shard 1 " + planned.string(), "--shard '1': no '/'");
  refused("study --merge " + dir.string(),
          "'" + dir.string() + "' is not a planned study: it has no snapshot.json");
  refused("study --shard 0/2 " + planned.string() + " --set plant.duration=4",
          "--set and --out belong to the plan");
  refused("study --run tiny-pid-s1-t0 " + planned.string(), "has no run 'tiny-pid-s1-t0'");

  // A run folder of another study: refused by --merge and --shard, and left as it was.
  const fs::path other = dir / "other";
  ASSERT_EQ(
      ffmpc(dir, "study " + config + " --plan " + other.string() + " --set plant.duration=3.1")
          .code,
      0);
  const fs::path folder = planned / "runs" / "tiny-pid-s19-t+2";
  fs::create_directories(folder);
  const std::string stranger =
      ffmpc::test::Json(
          {{"study", {{"id", "0123456789abcdef"}, {"run", "tiny-pid-s19-t+2"}, {"ok", true}}},
           {"wall_s", 1}})
          .dump() +
      "\n";
  std::ofstream(folder / "summary.json") << stranger;
  const std::string foreign = (folder / "summary.json").string() +
                              ": error: was written by the run 'tiny-pid-s19-t+2' of the study "
                              "0123456789abcdef, not by the run 'tiny-pid-s19-t+2' of this study";
  refused("study --merge " + planned.string(), foreign);
  refused("study --shard 0/2 " + planned.string(), foreign);
  refused("study --resume " + planned.string(), foreign);
  EXPECT_EQ(slurp(folder / "summary.json"), stranger);
  fs::remove_all(folder);

  // Edited by hand: the plan, then a config copy; another ffmpc's plan.
  const std::string snapshot = slurp(planned / "snapshot.json");
  const auto edited = [&](const std::string& from, const std::string& to) {
    std::string text = snapshot;
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    std::ofstream(planned / "snapshot.json") << text;
  };
  edited("\"plant.seed=71\"", "\"plant.seed=72\"");
  refused("study --shard 0/1 " + planned.string(),
          "snapshot.json: error: plan.id: snapshot.json was edited after the study was planned");
  edited("\"ffmpc\": \"", "\"ffmpc\": \"0.0.1-");  // json-by-hand: a file edited by hand
  refused("study --merge " + planned.string(), "plan.ffmpc: the study was planned by ffmpc 0.0.1-");
  std::ofstream(planned / "snapshot.json") << snapshot;
  std::ofstream(planned / "configs" / "tiny.toml", std::ios::app) << "# edited\n";
  refused("study --resume " + planned.string(),
          "configs[0].fnv1a64: configs/tiny.toml was edited after the study was planned");
  std::ofstream(planned / "snapshot.json") << "{\"configs\": [}";  // json-by-hand: broken
  refused("study --merge " + planned.string(),
          (planned / "snapshot.json").string() +
              ":1:14: error: invalid JSON: syntax error while parsing value - "
              "unexpected '}'");
  EXPECT_EQ(summaries(planned / "runs"), 0U);  // nothing ran
  fs::remove_all(dir);
}

}  // namespace
