// `ffmpc inspect`: the printed terms are those of the library, bad vectors are exit code 2.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "ffmpc_test/json.hpp"
#include "test_models.hpp"

namespace ffmpc::multibody::test {
namespace {

struct CommandResult {
  int exit_code;
  std::string out;  // stdout and stderr
};

CommandResult ffmpc(const std::string& args) {
  const std::string cmd = std::string(FFMPC_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  EXPECT_NE(p, nullptr);
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), p) != nullptr) out += buf.data();
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// The numbers of the JSON array `v`.
Eigen::VectorXd vector_of(const ffmpc::test::Json& v) {
  const std::vector<double> x = v.get<std::vector<double>>();
  return Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
}

TEST(FfmpcInspect, JsonMatchesTheLibraryOnTheReducedIiwa) {
  const std::string q = "0.1,0.5,-0.2,-1.1,0.3,0.7";
  const CommandResult r =
      ffmpc("inspect --urdf robots/iiwa14_ft_shell.urdf --lock A7=0 --frame contact --q " + q +
            " --v 0.5,0,0,0,0,1 --tau 1,2,3,4,5,6 --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const ffmpc::test::Json json = ffmpc::test::parse_json(r.out, "inspect --json");
  EXPECT_EQ(json.at("nq"), 6) << r.out;
  EXPECT_EQ(json.at("joint_names"), ffmpc::test::Json({"A1", "A2", "A3", "A4", "A5", "A6"}));
  EXPECT_EQ(json.at("mass_matrix").size(), 6U);
  EXPECT_EQ(json.at("mass_matrix")[0].size(), 6U);
  EXPECT_EQ(json.at("frame").at("name"), "contact");
  EXPECT_EQ(json.at("frame").at("rotation").size(), 3U);
  EXPECT_EQ(json.at("frame").at("jacobian").size(), 6U);
  const Model m = iiwa({{"A7", 0.0}});
  Data d(m);
  Eigen::VectorXd qv(6), vv(6), tv(6);
  qv << 0.1, 0.5, -0.2, -1.1, 0.3, 0.7;
  vv << 0.5, 0, 0, 0, 0, 1;
  tv << 1, 2, 3, 4, 5, 6;
  // Full precision: the printed numbers read back to the library's exactly.
  EXPECT_EQ(vector_of(json.at("gravity")), compute_generalized_gravity(m, d, qv));
  EXPECT_EQ(vector_of(json.at("nonlinear_effects")), nonlinear_effects(m, d, qv, vv));
  EXPECT_EQ(vector_of(json.at("aba")), aba(m, d, qv, vv, tv));
  forward_kinematics(m, d, qv);
  const SE3& p = update_frame_placement(m, d, *m.frame_id("contact"));
  EXPECT_EQ(vector_of(json.at("frame").at("translation")), Eigen::VectorXd(p.translation));
}

TEST(FfmpcInspect, TextSummary) {
  const CommandResult r = ffmpc("inspect --urdf robots/iiwa14_ft_shell.urdf");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("nq = 7, nv = 7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("A7"), std::string::npos);
  EXPECT_NE(r.out.find("mass matrix"), std::string::npos);
  EXPECT_NE(r.out.find("frame 'contact'"), std::string::npos);
}

TEST(FfmpcInspect, BadInputIsExitCodeTwo) {
  const std::string base = "inspect --urdf robots/iiwa14_ft_shell.urdf ";
  CommandResult r = ffmpc(base + "--lock A7=0 --q 0,0,0,0,0,0,0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("expected 6 values"), std::string::npos) << r.out;
  r = ffmpc(base + "--v 0,0,nan,0,0,0,0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--v"), std::string::npos) << r.out;
  r = ffmpc(base + "--tau 0,0,inf,0,0,0,0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = ffmpc(base + "--q 0,0,x,0,0,0,0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = ffmpc(base + "--frame contcat");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("'contact'"), std::string::npos) << r.out;
  r = ffmpc(base + "--lock A9=0");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  r = ffmpc("inspect --urdf robots/missing.urdf");
  EXPECT_EQ(r.exit_code, 2) << r.out;
}

}  // namespace
}  // namespace ffmpc::multibody::test
