// Agreement to 1e-9 with an independent implementation (MuJoCo, Debian's libmujoco-dev) on the
// iiwa at random states: mass matrix, bias forces h(q, v) and forward dynamics.

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Eigenvalues>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "test_models.hpp"

namespace ffmpc::multibody::test {
namespace {

struct MjModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct MjDataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// Our URDF with MuJoCo's compiler options: keep every body (no fusing of fixed joints) and the
// inertias exactly as written.
std::unique_ptr<mjModel, MjModelDeleter> load_mujoco() {
  std::ifstream in(iiwa_path);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = ss.str();
  const std::string tag = "<robot name=\"iiwa14_ft_shell\">";
  const std::size_t at = xml.find(tag);
  EXPECT_NE(at, std::string::npos);
  xml.insert(at + tag.size(),
             "<mujoco><compiler fusestatic=\"false\" balanceinertia=\"false\" "
             "discardvisual=\"true\"/></mujoco>");
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("ffmpc_iiwa_mujoco_" + std::to_string(getpid()) + ".urdf");
  std::ofstream(path) << xml;
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  std::filesystem::remove(path);
  EXPECT_NE(m, nullptr) << error;
  return std::unique_ptr<mjModel, MjModelDeleter>(m);
}

// An MJCF of our (fixed-joint-merged) Model, with each body's inertia given in its principal
// axes computed here in double precision: MuJoCo's own decomposition of a full URDF inertia is
// only accurate to about 1e-9, which would hide our errors at that level.
std::unique_ptr<mjModel, MjModelDeleter> mujoco_from_model(const Model& model) {
  std::ostringstream x;
  x.precision(17);
  x << "<mujoco><compiler angle=\"radian\"/><option gravity=\"" << model.gravity.transpose()
    << "\"/><worldbody>\n";
  auto quat = [](const Matrix3& r) {
    const Eigen::Quaterniond q(r);
    std::ostringstream o;
    o.precision(17);
    o << q.w() << " " << q.x() << " " << q.y() << " " << q.z();
    return o.str();
  };
  std::vector<std::size_t> open;  // bodies whose </body> is pending
  for (std::size_t i = 1; i < model.njoints(); ++i) {
    const Joint& j = model.joints[i];
    while (!open.empty() && open.back() != j.parent.value) {
      x << "</body>\n";
      open.pop_back();
    }
    const Inertia& y = model.inertias[i];
    Eigen::SelfAdjointEigenSolver<Matrix3> eig(y.rotational);
    Matrix3 axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) *= -1.0;
    x << "<body name=\"b" << i << "\" pos=\"" << j.placement.translation.transpose() << "\" quat=\""
      << quat(j.placement.rotation) << "\">"
      << "<joint name=\"" << j.name << "\" type=\""
      << (j.type == JointType::prismatic ? "slide" : "hinge") << "\" axis=\"" << j.axis.transpose()
      << "\" limited=\"false\"/>"
      << "<inertial pos=\"" << y.lever.transpose() << "\" quat=\"" << quat(axes) << "\" mass=\""
      << y.mass << "\" diaginertia=\"" << eig.eigenvalues().transpose() << "\"/>\n";
    open.push_back(i);
  }
  for (std::size_t k = 0; k < open.size(); ++k) x << "</body>\n";
  x << "</worldbody></mujoco>\n";
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("ffmpc_mjcf_" + std::to_string(getpid()) + ".xml");
  std::ofstream(path) << x.str();
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  std::filesystem::remove(path);
  EXPECT_NE(m, nullptr) << error << "\n" << x.str();
  return std::unique_ptr<mjModel, MjModelDeleter>(m);
}

struct Terms {
  Eigen::MatrixXd M;
  Eigen::VectorXd bias, qacc;
};

Terms mujoco_terms(mjModel* mjm, mjData* mjd, const Eigen::VectorXd& q, const Eigen::VectorXd& v,
                   const Eigen::VectorXd& tau) {
  const int n = mjm->nv;
  for (int i = 0; i < n; ++i) {
    mjd->qpos[i] = q[i];
    mjd->qvel[i] = v[i];
    mjd->qfrc_applied[i] = tau[i];
  }
  mj_forward(mjm, mjd);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> M(n, n);
  mj_fullM(mjm, M.data(), mjd->qM);
  return {M, Eigen::Map<const Eigen::VectorXd>(mjd->qfrc_bias, n),
          Eigen::Map<const Eigen::VectorXd>(mjd->qacc, n)};
}

void expect_agreement(const Model& m, mjModel* mjm, double tol_gravity, double tol) {
  ASSERT_EQ(mjm->nv, m.nv);
  // Rigid-body terms only: no constraints, contacts, damping or armature.
  mjm->opt.disableflags |= mjDSBL_CONSTRAINT | mjDSBL_CONTACT;
  for (int i = 0; i < mjm->nv; ++i) {
    ASSERT_EQ(mjm->dof_damping[i], 0.0);
    ASSERT_EQ(mjm->dof_armature[i], 0.0);
  }
  std::unique_ptr<mjData, MjDataDeleter> mjd(mj_makeData(mjm));
  Data d(m);
  std::mt19937 rng(9);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(m.nv);
  for (int t = 0; t < 50; ++t) {
    const Eigen::VectorXd q = random_vector(rng, m.nv, 2.5);
    const Eigen::VectorXd v = random_vector(rng, m.nv, 2.0);
    const Eigen::VectorXd tau = random_vector(rng, m.nv, 30.0);
    const Terms g = mujoco_terms(mjm, mjd.get(), q, zero, zero);
    EXPECT_LT(rel_error(compute_generalized_gravity(m, d, q), g.bias), tol_gravity);
    const Terms r = mujoco_terms(mjm, mjd.get(), q, v, tau);
    EXPECT_LT(rel_error(crba(m, d, q), r.M), tol);
    EXPECT_LT(rel_error(nonlinear_effects(m, d, q, v), r.bias), tol);
    EXPECT_LT(rel_error(aba(m, d, q, v, tau), r.qacc), tol);
  }
}

TEST(MultibodyMujoco, AgreesOnAnMjcfOfOurIiwaModel) {
  for (const LockedJoints& lock : {LockedJoints{}, LockedJoints{{"A7", 0.0}}}) {
    const Model m = iiwa(lock);
    auto mjm = mujoco_from_model(m);
    ASSERT_NE(mjm, nullptr);
    expect_agreement(m, mjm.get(), 1e-9, 1e-9);
  }
}

TEST(MultibodyMujoco, AgreesOnAnMjcfOfRandomChains) {
  for (int n = 1; n <= 12; ++n) {
    SCOPED_TRACE(n);
    const Model m = random_model(n, 300u + static_cast<unsigned>(n));
    auto mjm = mujoco_from_model(m);
    ASSERT_NE(mjm, nullptr);
    expect_agreement(m, mjm.get(), 1e-9, 1e-9);
  }
}

// MuJoCo's own URDF parser on our file checks the URDF reading and fixed-joint merging: the
// gravity torques (masses and centres of mass only) agree to round-off; the inertia-dependent
// terms to MuJoCo's accuracy on full inertias.
TEST(MultibodyMujoco, AgreesWithMujocosUrdfParser) {
  auto mjm = load_mujoco();
  ASSERT_NE(mjm, nullptr);
  expect_agreement(iiwa(), mjm.get(), 1e-12, 1e-7);
}

}  // namespace
}  // namespace ffmpc::multibody::test
