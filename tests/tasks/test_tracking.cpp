// The force_profile and trajectory_file tasks: their profiles, the trajectory file's parser and
// the errors of both (positions of keys, lines and columns of the file).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "force_profile.hpp"
#include "tracking.hpp"
#include "trajectory_file.hpp"

namespace ffmpc::tasks {
namespace {

TEST(Profile, StepHoldsEachSampleUntilTheNext) {
  const Profile<double> p({0.0, 1.0, 2.0}, {0.0, 30.0, 50.0}, Interpolation::step);
  EXPECT_EQ(p.at(-1.0), 0.0);
  EXPECT_EQ(p.at(0.999), 0.0);
  EXPECT_EQ(p.at(1.0), 30.0);
  EXPECT_EQ(p.at(1.5), 30.0);
  EXPECT_EQ(p.at(2.0), 50.0);
  EXPECT_EQ(p.at(9.0), 50.0);
}

TEST(Profile, LinearInterpolatesAndHoldsTheEnds) {
  const Profile<double> p({1.0, 2.0, 4.0}, {10.0, 30.0, 20.0}, Interpolation::linear);
  EXPECT_EQ(p.at(0.0), 10.0);
  EXPECT_DOUBLE_EQ(p.at(1.25), 15.0);
  EXPECT_DOUBLE_EQ(p.at(3.0), 25.0);
  EXPECT_EQ(p.at(5.0), 20.0);
}

TEST(Profile, RotationsInterpolateBySlerp) {
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  const Profile<Eigen::Quaterniond> p({0.0, 2.0}, {a, b}, Interpolation::linear);
  const Eigen::AngleAxisd half(p.at(0.5));
  EXPECT_NEAR(half.angle(), 0.25, 1e-12);
  EXPECT_NEAR((half.axis() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
}

constexpr const char* kFile = "line.csv";

Result<Profiles> parse(const std::string& text) {
  return parse_trajectory(text, kFile, Eigen::Quaterniond::Identity());
}

TEST(TrajectoryFile, ReadsColumnsInAnyOrderAndInterpolates) {
  auto p = parse(
      "# a comment\n"
      "\n"
      "t, z, y, x, force, qw, qx, qy, qz\n"
      "0.0, 0.01, 0.0, 0.6, 0.0, 1, 0, 0, 0\n"
      "2.0, 0.03, 0.2, 0.6, 40.0, 0, 0, 0, 1\n");
  ASSERT_TRUE(p) << p.error().to_string();
  EXPECT_NEAR((p->position.at(1.0) - Eigen::Vector3d(0.6, 0.1, 0.02)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(p->force.at(0.5), 10.0);
  EXPECT_EQ(p->position.at(3.0), Eigen::Vector3d(0.6, 0.2, 0.03));
  // Halfway between the identity and a half turn about z: a quarter turn.
  EXPECT_NEAR(Eigen::AngleAxisd(p->rotation.at(1.0)).angle(), std::numbers::pi / 2, 1e-12);
}

TEST(TrajectoryFile, OrientationAndForceAreOptional) {
  const Eigen::Quaterniond held(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  auto p = parse_trajectory("t,x,y,z\n0,0.6,0,0.01\n", kFile, held);
  ASSERT_TRUE(p) << p.error().to_string();
  EXPECT_TRUE(p->rotation.empty());
  EXPECT_TRUE(p->force.empty());
  EXPECT_TRUE(p->held_rotation.isApprox(held));
}

// The error's text, which must name the file, line and column.
std::string refusal(const std::string& text) {
  auto p = parse(text);
  EXPECT_FALSE(p);
  return p ? "accepted" : p.error().to_string();
}

TEST(TrajectoryFile, AMalformedFileIsAnErrorNamingTheLineAndColumn) {
  // A cell that is not a number: line 3, the column of the cell.
  std::string e = refusal("t,x,y,z\n0,0.6,0,0.01\n1,0.6,0.o5,0.01\n");
  EXPECT_NE(e.find("line.csv:3:7: error:"), std::string::npos) << e;
  EXPECT_NE(e.find("'0.o5' is not a number (column 'y')"), std::string::npos) << e;
  // A row with a value missing.
  e = refusal("t,x,y,z\n0,0.6,0,0.01\n1,0.6,0.01\n");
  EXPECT_NE(e.find("line.csv:3:1: error: has 3 values"), std::string::npos) << e;
  // An unknown column, a missing one, a partial quaternion.
  e = refusal("t,x,y,z,fz\n0,0.6,0,0.01,1\n");
  EXPECT_NE(e.find("line.csv:1:9: error: unknown column 'fz'"), std::string::npos) << e;
  e = refusal("t,x,y\n0,0.6,0\n");
  EXPECT_NE(e.find("line.csv:1:1: error: the header has no column 'z'"), std::string::npos) << e;
  e = refusal("t,x,y,z,qw,qx\n0,0.6,0,0.01,1,0\n");
  EXPECT_NE(e.find("all four columns"), std::string::npos) << e;
  // Times that do not increase.
  e = refusal("t,x,y,z\n0,0.6,0,0.01\n0,0.6,0,0.01\n");
  EXPECT_NE(e.find("line.csv:3:1: error: time 0 is not after"), std::string::npos) << e;
  // No rows; nothing at all.
  EXPECT_NE(refusal("t,x,y,z\n").find("no rows"), std::string::npos);
  EXPECT_NE(refusal("# only a comment\n").find("no header"), std::string::npos);
}

// The terms of the force-feedback polishing config as a task sees them.
mpc::TaskContext context() {
  mpc::TaskContext c;
  c.horizon = 5;
  c.dt = 0.003;
  const auto term = [](std::string name, Eigen::Index nr, Eigen::Index reference) {
    mpc::CostTerm t;
    t.name = std::move(name);
    t.nr = nr;
    t.reference_size = reference;
    t.configured.name = t.name;
    return t;
  };
  c.terms = {term("state_q", 6, 6), term("translation", 3, 3), term("rotation", 3, 9),
             term("force", 1, 1)};
  return c;
}

Error force_profile_refusal(const std::string& task_toml) {
  auto config = Config::parse("[task]\n" + task_toml, "task.toml");
  EXPECT_TRUE(config) << config.error().to_string();
  auto task = make_force_profile(*config->root().table("task"), context());
  EXPECT_FALSE(task);
  return task ? Error(ErrorKind::runtime, "accepted") : task.error();
}

TEST(ForceProfile, RefusesBadKeysAtTheirPosition) {
  constexpr const char* kGood = "position = [0.65, 0.0, 0.01]\ntimes = [0.0, 1.0]\n";
  std::string e = force_profile_refusal(std::string(kGood) + "forces = [0.0]\n").to_string();
  EXPECT_NE(e.find("task.toml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("'task.forces' needs one force per time (2), got 1"), std::string::npos) << e;
  e = force_profile_refusal("position = [0.65, 0.0, 0.01]\ntimes = [1.0, 1.0]\nforces = [1, 2]\n")
          .to_string();
  EXPECT_NE(e.find("must increase strictly"), std::string::npos) << e;
  // A cost name the problem lacks is an error at the key, with a did-you-mean.
  e = force_profile_refusal(std::string(kGood) + "forces = [0.0, 1.0]\nforce_cost = \"forec\"\n")
          .to_string();
  EXPECT_NE(e.find("task.toml:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("names no [[cost]] term 'forec'; did you mean 'force'"), std::string::npos) << e;
  // A term whose reference is not a position.
  e = force_profile_refusal(std::string(kGood) +
                            "forces = [0.0, 1.0]\ntranslation_cost = \"rotation\"\n")
          .to_string();
  EXPECT_NE(e.find("reference has 9 values"), std::string::npos) << e;
  e = force_profile_refusal(std::string(kGood) +
                            "forces = [0.0, 1.0]\ncontact_axes_weights = [1.0, 1.0]\n")
          .to_string();
  EXPECT_NE(e.find("'task.contact_axes_weights' needs 3 values, got 2"), std::string::npos) << e;
}

TEST(ForceProfile, AcceptsTheShippedKeys) {
  auto config = Config::parse(
      "[task]\nposition = [0.65, 0.0, 0.01]\ntimes = [0.0, 1.0]\nforces = [0.0, 30.0]\n"
      "interpolation = \"linear\"\ncontact_axes_weights = [1.0, 1.0, 0.0]\n",
      "task.toml");
  ASSERT_TRUE(config);
  auto task = make_force_profile(*config->root().table("task"), context());
  ASSERT_TRUE(task) << task.error().to_string();
  EXPECT_TRUE(config->check_unknown_keys()) << config->check_unknown_keys().error().to_string();
  // The offline solve turns off the three terms the task drives.
  EXPECT_EQ((*task)->offline_disabled().size(), 3u);
}

}  // namespace
}  // namespace ffmpc::tasks
