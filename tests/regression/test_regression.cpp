// The project's equality baseline: `ffmpc run` of the shipped polishing configs for 4 s, whose
// log.csv must equal, on every column of every row, the log that main wrote before the redesign
// (tests/regression/data/<isa>/<case>.csv.gz) to 1e-12 (relative above 1). Floating-point results
// depend on the instruction set the build vectorises for (FMA, AVX2, AVX-512 change rounding), so
// the baselines are kept per instruction set; a build for one without a baseline skips the test
// and says so. A column the baseline has not (a log may gain columns) is not compared.
//
// FFMPC_REGRESSION_REGENERATE=1 writes this build's logs as the baseline of its instruction set:
// do it only when an issue says results may change, and say so in the commit.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ffmpc_test/child_process.hpp"
#include "ffmpc_test/instruction_set.hpp"

namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name;
  std::string config;  // relative to the source tree
  std::vector<std::string> set;
};

std::vector<Case> cases() {
  return {
      {"classical", "configs/polishing_classical.toml", {}},
      {"torque_feedback", "configs/polishing_torque_feedback.toml", {}},
      {"force_feedback", "configs/polishing_force_feedback.toml", {}},
      {"force_feedback_per_node",
       "configs/polishing_force_feedback.toml",
       {"task.switch=per_node"}},
  };
}

// For GoogleTest's messages.
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  return out;
}

// Parses a CSV text whose first line names the columns; the error names the line.
bool parse_csv(std::istream& in, Table& table, std::string& error) {
  std::string line;
  if (!std::getline(in, line)) {
    error = "empty file";
    return false;
  }
  table.columns = split(line);
  for (int n = 2; std::getline(in, line); ++n) {
    const std::vector<std::string> cells = split(line);
    if (cells.size() != table.columns.size()) {
      error = "line " + std::to_string(n) + " has " + std::to_string(cells.size()) +
              " cells, the header " + std::to_string(table.columns.size());
      return false;
    }
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const auto [end, ec] =
          std::from_chars(cells[c].data(), cells[c].data() + cells[c].size(), row[c]);
      if (ec != std::errc() || end != cells[c].data() + cells[c].size()) {
        error = "line " + std::to_string(n) + ", column '" + table.columns[c] +
                "': not a number: '" + cells[c] + "'";
        return false;
      }
    }
    table.rows.push_back(std::move(row));
  }
  return true;
}

std::string shell_quote(const fs::path& p) {
  return "'" + p.string() + "'";
}

bool read_gzip(const fs::path& path, Table& table, std::string& error) {
  const std::string command = "gzip -dc " + shell_quote(path);
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) {
    error = "cannot run " + command;
    return false;
  }
  std::string text;
  char buffer[1 << 16];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) text.append(buffer, n);
  if (::pclose(pipe) != 0) {
    error = command + " failed";
    return false;
  }
  std::istringstream in(text);
  return parse_csv(in, table, error);
}

bool equal(double baseline, double now) {
  if (std::isnan(baseline) || std::isnan(now)) return std::isnan(baseline) && std::isnan(now);
  return std::abs(baseline - now) <= 1e-12 * std::max(1.0, std::abs(baseline));
}

class Regression : public testing::TestWithParam<Case> {};

TEST_P(Regression, LogEqualsTheBaseline) {
  const Case& c = GetParam();
  const std::string isa = ffmpc::test::instruction_set();
  const fs::path baseline =
      fs::path(FFMPC_SOURCE_DIR) / "tests/regression/data" / isa / (c.name + ".csv.gz");
  const bool regenerate = std::getenv("FFMPC_REGRESSION_REGENERATE") != nullptr;
  if (!regenerate && !fs::exists(baseline)) {
    GTEST_SKIP() << "no regression baseline for this build's instruction set (" << isa
                 << "): tests/regression/data/ has "
                 << "the sets of the machines it was generated on (README.md there)";
  }

  const fs::path work = fs::path(FFMPC_REGRESSION_WORK_DIR) / (c.name + "-" + isa);
  fs::remove_all(work);
  fs::create_directories(work.parent_path());
  std::vector<std::string> argv = {FFMPC_BINARY, "-q",
                                   "run",        std::string(FFMPC_SOURCE_DIR) + "/" + c.config,
                                   "--set",      "plant.duration=4.0",
                                   "--out",      work.string()};
  for (const std::string& s : c.set) {
    argv.push_back("--set");
    argv.push_back(s);
  }
  const std::string output = work.string() + ".out";
  fs::remove(output);
  auto child = ffmpc::test::ChildProcess::spawn(argv, output);
  ASSERT_TRUE(child.has_value());
  const auto status = child->wait(std::chrono::minutes(5));
  std::ifstream printed(output);
  const std::string text((std::istreambuf_iterator<char>(printed)), {});
  ASSERT_EQ(status, 0) << "ffmpc run failed:\n" << text;

  const fs::path log = work / "log.csv";
  if (regenerate) {
    fs::create_directories(baseline.parent_path());
    const std::string command = "gzip -9n -c " + shell_quote(log) + " > " + shell_quote(baseline);
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    GTEST_SKIP() << "wrote " << baseline;
  }

  Table expected, actual;
  std::string error;
  ASSERT_TRUE(read_gzip(baseline, expected, error)) << baseline << ": " << error;
  std::ifstream in(log);
  ASSERT_TRUE(parse_csv(in, actual, error)) << log << ": " << error;
  ASSERT_EQ(actual.rows.size(), expected.rows.size()) << "rows of " << log;

  std::vector<std::size_t> index;
  for (const std::string& name : expected.columns) {
    const auto found = std::find(actual.columns.begin(), actual.columns.end(), name);
    ASSERT_NE(found, actual.columns.end()) << log << " has no column '" << name << "'";
    index.push_back(static_cast<std::size_t>(found - actual.columns.begin()));
  }
  std::size_t mismatches = 0;
  std::ostringstream first;
  for (std::size_t r = 0; r < expected.rows.size(); ++r) {
    for (std::size_t c2 = 0; c2 < index.size(); ++c2) {
      const double b = expected.rows[r][c2];
      const double a = actual.rows[r][index[c2]];
      if (equal(b, a)) continue;
      if (++mismatches <= 10) {
        first.precision(17);
        first << "  row " << r + 1 << " (t = " << expected.rows[r][0] << "), "
              << expected.columns[c2] << ": baseline " << b << ", now " << a << "\n";
      }
    }
  }
  EXPECT_EQ(mismatches, 0u) << mismatches << " cells of " << log << " differ from " << baseline
                            << " by more than 1e-12; the first:\n"
                            << first.str();
}

INSTANTIATE_TEST_SUITE_P(Polishing, Regression, testing::ValuesIn(cases()),
                         [](const testing::TestParamInfo<Case>& info) { return info.param.name; });

}  // namespace
