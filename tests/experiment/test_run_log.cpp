#include "ffmpc/experiment/run_log.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace ffmpc::experiment {
namespace {

std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("ffmpc_test_run_log_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(RunLog, HeaderNamesEveryColumnOfTheIssue) {
  EXPECT_EQ(log_header(2, 2, 1),
            "t,q_0,q_1,v_0,v_1,tau_des_0,tau_meas_0,tau_requested_0,lambda_true_z,lambda_meas_z,"
            "lambda_ref_z,"
            "p_x,p_y,p_z,pref_x,pref_y,pref_z,push_force_x,push_force_y,push_force_z,"
            "push_torque_x,push_torque_y,push_torque_z,sqp_iterations,kkt");
}

TEST(RunLog, NumbersAreShortestRoundTrip) {
  std::string s;
  for (const double x : {0.0, -0.0, 0.001, 1.0 / 3.0, -2.5e-12, 50.0}) {
    append_number(s, x);
    s += ' ';
  }
  EXPECT_EQ(s, "0 0 0.001 0.3333333333333333 -2.5e-12 50 ");
  const double third = std::stod("0.3333333333333333");
  EXPECT_EQ(third, 1.0 / 3.0);
}

TEST(RunLog, WritesRowsAndTimingAndFlushes) {
  const auto dir = fresh_dir("rows");
  auto log = RunLog::create(dir, 2, 2, 2);
  ASSERT_TRUE(log) << log.error().to_string();
  LogRow row;
  row.q = Eigen::Vector2d(0.1, -0.2);
  row.v = Eigen::Vector2d(0.0, 1.0);
  row.tau_des = Eigen::Vector2d(3.0, 4.0);
  row.tau_meas = Eigen::Vector2d(3.5, 4.5);
  row.t = 0.0005;
  row.lambda_true_z = 49.5;
  row.lambda_meas_z = 49.51;
  row.lambda_ref_z = 50.0;
  row.p = Eigen::Vector3d(0.65, 0.0, 0.01);
  row.p_ref = Eigen::Vector3d(0.66, 0.0, 0.01);
  row.push_force = Eigen::Vector3d(0.0, 40.0, 0.0);
  row.push_torque = Eigen::Vector3d(0.0, 0.0, 1.5);
  row.sqp_iterations = 3;
  row.kkt = 1e-5;
  log->write(row);
  log->write_timing(0.0, 0.00125, 3, 1e-5);
  ASSERT_TRUE(log->flush());
  const std::string text = slurp(dir / "log.csv");
  EXPECT_EQ(text,
            log_header(2, 2, 2) +
                "\n0.0005,0.1,-0.2,0,1,3,4,3.5,4.5,49.5,49.51,50,0.65,0,0.01,0.66,0,0.01,0,40,"
                "0,0,0,1.5,3,1e-05\n");
  EXPECT_EQ(slurp(dir / "timing.csv"), "t,solve_ms,sqp_iterations,kkt\n0,1.25,3,1e-05\n");
}

TEST(RunLog, RefusesADirectoryThatDoesNotExist) {
  auto log = RunLog::create("/nonexistent/ffmpc/dir", 1, 1, 1);
  ASSERT_FALSE(log);
  EXPECT_EQ(log.error().kind(), ErrorKind::io);
}

// /dev/full fails every write with ENOSPC: the first failed write (inside end_line, whose caller
// cannot see it) is kept, and every later flush, status and sync returns it naming the file.
TEST(StreamFile, AWriteErrorIsStickyAndNamesTheFile) {
  auto csv = StreamFile::create("/dev/full", "a,b");
  ASSERT_TRUE(csv) << csv.error().to_string();
  EXPECT_TRUE(csv->status());
  for (int i = 0; i < 10000; ++i) {
    csv->buffer() += "0.123456789,0.987654321";
    csv->end_line();
  }
  const auto first = csv->status();
  ASSERT_FALSE(first) << "no write reached the file";
  EXPECT_EQ(first.error().kind(), ErrorKind::io);
  EXPECT_EQ(first.error().message(), "cannot write '/dev/full': No space left on device");
  const auto again = csv->flush();
  ASSERT_FALSE(again);
  EXPECT_EQ(again.error().message(), first.error().message());
  EXPECT_FALSE(csv->sync());
}

}  // namespace
}  // namespace ffmpc::experiment
