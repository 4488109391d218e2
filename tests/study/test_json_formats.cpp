// The JSON files ffmpc writes with nlohmann-json hold what the hand-assembled writer before it
// wrote (tests/study/data/json_before/README.md): the same study, run and plugin list parse to
// the same values, with the same keys in the same order. Numbers of a simulation are compared on
// the instruction set the fixture was made with (results change in the last bits with it); keys,
// order and types are compared on every build.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ffmpc_test/instruction_set.hpp"
#include "ffmpc_test/json.hpp"

namespace {

namespace fs = std::filesystem;
using ffmpc::test::Json;

const fs::path kBefore = fs::path(FFMPC_SOURCE_DIR) / "tests/study/data/json_before";
// The instruction set of the build that wrote the fixture.
constexpr const char* kFixtureIsa = "avx512";

// Paths in a file, "*" for any array index or object key: what depends on the machine (wall
// time, folders, the plan's hash over them), not on the writer.
using Skipped = std::set<std::string>;

struct Comparison {
  const Skipped& skipped;
  bool values;       // compare the numbers, not only the keys and types
  double tolerance;  // relative, above 1
};

std::string category(const Json& j) {
  return j.is_number() ? "number" : j.type_name();  // 0 (integer) and 0.0 are one number
}

bool is_skipped(const Skipped& skipped, const std::vector<std::string>& path) {
  for (const std::string& pattern : skipped) {
    std::vector<std::string> parts;
    std::stringstream ss(pattern);
    for (std::string p; std::getline(ss, p, '/');) {
      if (!p.empty()) parts.push_back(p);
    }
    if (parts.size() != path.size()) continue;
    bool match = true;
    for (std::size_t i = 0; i < parts.size() && match; ++i) {
      match = parts[i] == "*" || parts[i] == path[i];
    }
    if (match) return true;
  }
  return false;
}

std::string pointer(const std::vector<std::string>& path) {
  std::string out;
  for (const std::string& p : path) out += "/" + p;
  return out.empty() ? "/" : out;
}

// Every difference of `after` from `before` (nothing when they hold the same values under the
// same keys in the same order).
void compare(const Json& before, const Json& after, std::vector<std::string>& path,
             const Comparison& c, std::vector<std::string>& differences) {
  if (is_skipped(c.skipped, path)) return;
  const std::string where = pointer(path);
  if (category(before) != category(after)) {
    differences.push_back(where + ": " + before.dump() + " became " + after.dump());
    return;
  }
  if (before.is_object()) {
    std::vector<std::string> keys_before, keys_after;
    for (const auto& [k, v] : before.items()) keys_before.push_back(k);
    for (const auto& [k, v] : after.items()) keys_after.push_back(k);
    if (keys_before != keys_after) {
      differences.push_back(where + ": keys " + Json(keys_before).dump() + " became " +
                            Json(keys_after).dump());
      return;
    }
    for (const std::string& k : keys_before) {
      path.push_back(k);
      compare(before.at(k), after.at(k), path, c, differences);
      path.pop_back();
    }
  } else if (before.is_array()) {
    if (before.size() != after.size()) {
      differences.push_back(where + ": " + std::to_string(before.size()) + " elements became " +
                            std::to_string(after.size()));
      return;
    }
    for (std::size_t i = 0; i < before.size(); ++i) {
      path.push_back(std::to_string(i));
      compare(before[i], after[i], path, c, differences);
      path.pop_back();
    }
  } else if (before.is_number()) {
    if (!c.values) return;
    const double a = before.get<double>(), b = after.get<double>();
    if (!(std::abs(a - b) <= c.tolerance * std::max(1.0, std::abs(a)))) {
      differences.push_back(where + ": " + before.dump() + " became " + after.dump());
    }
  } else if (before != after) {
    differences.push_back(where + ": " + before.dump() + " became " + after.dump());
  }
}

void expect_same(const Json& before, const Json& after, const Skipped& skipped, bool values,
                 double tolerance, const std::string& what) {
  std::vector<std::string> path, differences;
  compare(before, after, path, {skipped, values, tolerance}, differences);
  std::string list;
  for (const std::string& d : differences) list += "\n  " + d;
  EXPECT_TRUE(differences.empty()) << what << " differs from the fixture's:" << list;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class JsonFormats : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ffmpc-json-formats-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(dir_);
  }
  // `ffmpc ARGS`, its output into `name`.txt; the exit code.
  int ffmpc(const std::string& args, const std::string& name) const {
    const std::string cmd = std::string(FFMPC_BINARY) + " " + args + " > " +
                            (dir_ / (name + ".txt")).string() + " 2>&1";
    return std::system(cmd.c_str());
  }
  [[nodiscard]] std::string output(const std::string& name) const {
    return slurp(dir_ / (name + ".txt"));
  }
  // Whether this build's simulation gives the fixture's numbers to the last bits.
  static bool same_isa() { return ffmpc::test::instruction_set() == kFixtureIsa; }
  static void note_isa() {
    if (!same_isa()) {
      std::printf("a %s build: the simulation's numbers are not compared (the fixture is %s)\n",
                  ffmpc::test::instruction_set().c_str(), kFixtureIsa);
    }
  }
  fs::path dir_;
};

TEST_F(JsonFormats, AStudyWritesTheStudyJsonSnapshotAndRecordsOfBefore) {
  // The fixture's study, its variant's config taken from this source tree.
  std::string study = slurp(kBefore / "tiny_study.toml");
  const std::string from = "@SOURCE_DIR@/configs/";
  const std::size_t at = study.find(from);
  ASSERT_NE(at, std::string::npos) << study;
  study.replace(at, from.size(), std::string(FFMPC_SOURCE_DIR) + "/configs/");
  std::ofstream(dir_ / "tiny_study.toml") << study;
  const fs::path out = dir_ / "study";
  ASSERT_EQ(ffmpc("study " + (dir_ / "tiny_study.toml").string() + " --out " + out.string() +
                      " --progress none",
                  "study"),
            0)
      << output("study");
  note_isa();
  const fs::path before = kBefore / "study";
  expect_same(ffmpc::test::read_json(before / "study.json"),
              ffmpc::test::read_json(out / "study.json"),
              {"/study/config", "/study/wall_seconds", "/runs/*/wall_seconds"}, same_isa(), 1e-12,
              "study.json");
  for (const char* run : {"force_feedback-pid-s19-t0", "force_feedback-pid-s71-t0"}) {
    expect_same(ffmpc::test::read_json(before / "runs" / run / "summary.json"),
                ffmpc::test::read_json(out / "runs" / run / "summary.json"),
                {"/wall_s", "/real_time_factor", "/solver/mean_solve_ms", "/solver/max_solve_ms",
                 "/study/id"},
                same_isa(), 1e-12, std::string("runs/") + run + "/summary.json");
  }
  // The plan's hash changed with its definition (the file's text before, its values now).
  expect_same(ffmpc::test::read_json(before / "snapshot.json"),
              ffmpc::test::read_json(out / "snapshot.json"),
              {"/plan/format", "/plan/ffmpc", "/plan/id", "/study/config", "/configs/*/file",
               "/variants/*/files/*/file", "/runs/*/command"},
              true, 0.0, "snapshot.json");
  // tables.md, made from the same values, below its first line (the study file's path).
  const auto body = [](const std::string& text) { return text.substr(text.find('\n')); };
  if (same_isa()) {
    EXPECT_EQ(body(slurp(before / "tables.md")), body(slurp(out / "tables.md")));
  }
}

TEST_F(JsonFormats, ARunWritesTheSummaryOfBefore) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(ffmpc("run " + std::string(FFMPC_SOURCE_DIR) +
                      "/configs/polishing_force_feedback.toml --set plant.duration=1.5 --set "
                      "metrics.start=0.5 --progress none --out " +
                      out.string(),
                  "run"),
            0)
      << output("run");
  note_isa();
  expect_same(ffmpc::test::read_json(kBefore / "run_summary.json"),
              ffmpc::test::read_json(out / "summary.json"),
              {"/wall_s", "/real_time_factor", "/solver/mean_solve_ms", "/solver/max_solve_ms"},
              same_isa(), 1e-12, "summary.json");
}

// Each entry of the fixture's list against this build's entry of that name (a build without
// some plugin lists fewer), the folders aside.
TEST_F(JsonFormats, PluginsJsonListsTheEntriesOfBefore) {
  ASSERT_EQ(ffmpc("plugins --json", "plugins"), 0) << output("plugins");
  const Json before = ffmpc::test::read_json(kBefore / "plugins.json");
  const Json after = ffmpc::test::parse_json(output("plugins"), "plugins --json");
  ASSERT_TRUE(after.is_array());
  ASSERT_FALSE(after.empty());
  EXPECT_EQ(after[0].at("name"), "builtin");
  std::size_t found = 0;
  for (const Json& entry : before) {
    for (const Json& now : after) {
      if (now.at("name") != entry.at("name")) continue;
      ++found;
      expect_same(entry, now, {"/file", "/version", "/abi"}, true, 0.0,
                  "plugins --json entry " + entry.at("name").get<std::string>());
    }
  }
  EXPECT_GE(found, 2U) << output("plugins");
}

TEST_F(JsonFormats, InspectJsonHoldsTheModelOfBefore) {
  ASSERT_EQ(ffmpc("inspect --urdf " + std::string(FFMPC_SOURCE_DIR) +
                      "/robots/iiwa14_ft_shell.urdf --q 0.1,0.2,0.3,0.4,0.5,0.6,0.7 --v "
                      "0.1,0,0,0,0,0,0.2 --json",
                  "inspect"),
            0)
      << output("inspect");
  // Rigid-body algorithms without a time loop: equal to rounding on every instruction set.
  expect_same(ffmpc::test::read_json(kBefore / "inspect.json"),
              ffmpc::test::parse_json(output("inspect"), "inspect --json"), {}, true, 1e-12,
              "inspect --json");
}

}  // namespace
