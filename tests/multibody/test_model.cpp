// Model building from URDF, reduced models, and the errors a user can meet.

#include <gtest/gtest.h>

#include <cmath>

#include "test_models.hpp"

// urdfdom leaks the links of a URDF whose joints form a loop inside its own parser
// (urdf::parseURDF), which AJointLoopIsAnErrorNotARecursion feeds it; LeakSanitizer reads this
// hook in a sanitizer build and ignores those leaks only.
extern "C" const char* __lsan_default_suppressions() {
  return "leak:liburdfdom_model.so\n";
}

namespace ffmpc::multibody::test {
namespace {

TEST(MultibodyModel, LoadsTheIiwa) {
  const Model m = iiwa();
  EXPECT_EQ(m.nq, 7u);
  EXPECT_EQ(m.nv, 7u);
  const std::vector<std::string> names{"A1", "A2", "A3", "A4", "A5", "A6", "A7"};
  EXPECT_EQ(m.joint_names(), names);
  Eigen::VectorXd effort(7);
  effort << 320, 320, 176, 176, 110, 40, 40;
  EXPECT_EQ(m.effort_limit, effort);
  EXPECT_NEAR(m.velocity_limit[3], 75.0 * M_PI / 180.0, 1e-4);
  EXPECT_NEAR(m.upper_position_limit[6], 3.05433, 1e-12);
  EXPECT_TRUE(m.damping.isZero());
  EXPECT_TRUE(m.friction.isZero());
  // 5 (base, fixed to the world) + links; everything on a moving body except the base.
  EXPECT_NEAR(
      m.total_mass(),
      5 + 3.94781 + 4.50275 + 2.45520 + 2.61155 + 3.41 + 3.38795 + 0.35432 + 0.07937 + 0.014,
      1e-12);
  for (const char* f : {"world", "A0", "iiwa_base", "A1", "L1", "L7", "kuka_to_ee_joint",
                        "assembled_ee", "EE", "contact"}) {
    EXPECT_TRUE(m.frame_id(f).has_value()) << f;
  }
  EXPECT_EQ(m.frame(*m.frame_id("contact")).parent, JointId{7});
}

TEST(MultibodyModel, LockingA7LeavesSixDofAndTheSameDynamics) {
  const Model full = iiwa();
  const Model reduced = iiwa({{"A7", 0.3}});
  EXPECT_EQ(reduced.nv, 6u);
  EXPECT_EQ(reduced.joint_names().back(), "A6");
  EXPECT_EQ(reduced.effort_limit.size(), 6);
  EXPECT_NEAR(reduced.total_mass(), full.total_mass(), 1e-12);
  Data df(full), dr(reduced);
  std::mt19937 rng(3);
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd q7 = random_vector(rng, 7, 2.0);
    q7[6] = 0.3;
    const Eigen::VectorXd q6 = q7.head(6);
    const Eigen::MatrixXd M7 = crba(full, df, q7);
    const Eigen::MatrixXd M6 = crba(reduced, dr, q6);
    EXPECT_LT(rel_error(M6, Eigen::MatrixXd(M7.topLeftCorner(6, 6))), 1e-12);
    EXPECT_LT(rel_error(Eigen::VectorXd(compute_generalized_gravity(reduced, dr, q6)),
                        Eigen::VectorXd(compute_generalized_gravity(full, df, q7).head(6))),
              1e-12);
    const FrameId cf = *full.frame_id("contact"), cr = *reduced.frame_id("contact");
    forward_kinematics(full, df, q7);
    forward_kinematics(reduced, dr, q6);
    EXPECT_TRUE(update_frame_placement(full, df, cf)
                    .homogeneous()
                    .isApprox(update_frame_placement(reduced, dr, cr).homogeneous(), 1e-12));
  }
}

TEST(MultibodyModel, LockOfAnUnknownJointNamesTheClosest) {
  const Result<Model> m = load_urdf(iiwa_path, {{"A8", 0.0}});
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().kind(), ErrorKind::not_found);
  EXPECT_NE(m.error().to_string().find("'A8'"), std::string::npos) << m.error().to_string();
  EXPECT_NE(m.error().to_string().find("did you mean"), std::string::npos);
  EXPECT_NE(m.error().to_string().find(iiwa_path), std::string::npos);
}

TEST(MultibodyModel, MissingFile) {
  const Result<Model> m = load_urdf("robots/no_such_robot.urdf");
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().kind(), ErrorKind::not_found);
  EXPECT_EQ(m.error().exit_code(), 2);
  EXPECT_NE(m.error().to_string().find("robots/no_such_robot.urdf"), std::string::npos);
}

TEST(MultibodyModel, MalformedXmlGivesTheLine) {
  const std::string xml = "<robot name=\"r\">\n<link name=\"a\">\n</robot>\n";
  const Result<Model> m = parse_urdf(xml, "bad.urdf");
  ASSERT_FALSE(m.has_value());
  EXPECT_EQ(m.error().kind(), ErrorKind::parse);
  ASSERT_FALSE(m.error().context().empty());
  EXPECT_EQ(m.error().context().front().file, "bad.urdf");
  EXPECT_GE(m.error().context().front().line, 2) << m.error().to_string();
  EXPECT_EQ(m.error().to_string().rfind("bad.urdf:", 0), 0u) << m.error().to_string();
}

TEST(MultibodyModel, GeometryOfTheLinksForDrawingThem) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"base\"><collision><origin xyz=\"0.1 0 0\" rpy=\"0 "
      "1.5707963267948966 0\"/><geometry><cylinder radius=\"0.07\" length=\"0.2\"/></geometry>"
      "</collision></link>"
      "<joint name=\"j\" type=\"revolute\"><origin xyz=\"0 0 0.3\"/><parent link=\"base\"/>"
      "<child link=\"tool\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" "
      "velocity=\"1\"/></joint>"
      "<link name=\"tool\"><inertial><origin xyz=\"0 0 0.05\"/><mass value=\"2\"/><inertia "
      "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"
      "<visual><geometry><mesh filename=\"package://p/tool.stl\" scale=\"0.001 0.001 "
      "0.001\"/></geometry></visual><visual><origin xyz=\"0 0 0.1\"/><geometry><box size=\"1 2 "
      "3\"/></geometry></visual><collision><geometry><sphere radius=\"0.015\"/></geometry>"
      "</collision></link></robot>";
  const auto links = parse_urdf_geometry(xml, "r.urdf");
  ASSERT_TRUE(links.has_value()) << links.error().to_string();
  ASSERT_EQ(links->size(), 2u);
  const LinkGeometry& base = (*links)[0];
  EXPECT_EQ(base.name, "base");
  EXPECT_TRUE(base.visual.empty());
  EXPECT_FALSE(base.mass.has_value());
  ASSERT_EQ(base.collision.size(), 1u);
  EXPECT_EQ(base.collision[0].type, LinkShape::Type::cylinder);
  EXPECT_EQ(base.collision[0].radius, 0.07);
  EXPECT_EQ(base.collision[0].length, 0.2);
  EXPECT_TRUE(base.collision[0].origin.translation.isApprox(Vector3(0.1, 0, 0)));
  // The cylinder's z axis along the link's x.
  EXPECT_TRUE((base.collision[0].origin.rotation * Vector3::UnitZ()).isApprox(Vector3::UnitX()));
  ASSERT_EQ(base.child_joint_origins.size(), 1u);
  EXPECT_EQ(base.child_joint_origins[0], Vector3(0, 0, 0.3));

  const LinkGeometry& tool = (*links)[1];
  EXPECT_EQ(tool.mass, 2.0);
  EXPECT_EQ(tool.center_of_mass, Vector3(0, 0, 0.05));
  EXPECT_TRUE(tool.child_joint_origins.empty());
  ASSERT_EQ(tool.visual.size(), 2u);
  EXPECT_EQ(tool.visual[0].type, LinkShape::Type::mesh);
  EXPECT_EQ(tool.visual[0].filename, "package://p/tool.stl");
  EXPECT_EQ(tool.visual[0].size, Vector3(0.001, 0.001, 0.001));
  EXPECT_EQ(tool.visual[1].type, LinkShape::Type::box);
  EXPECT_EQ(tool.visual[1].size, Vector3(1, 2, 3));
  EXPECT_EQ(tool.visual[1].origin.translation, Vector3(0, 0, 0.1));
  ASSERT_EQ(tool.collision.size(), 1u);
  EXPECT_EQ(tool.collision[0].type, LinkShape::Type::sphere);
  EXPECT_EQ(tool.collision[0].radius, 0.015);

  const auto iiwa =
      parse_urdf_geometry("<robot name=\"r\">\n<link name=\"a\">\n</robot>\n", "bad.urdf");
  ASSERT_FALSE(iiwa.has_value());
  EXPECT_EQ(iiwa.error().to_string().rfind("bad.urdf:", 0), 0u) << iiwa.error().to_string();
}

// Found by fuzz_urdf (corpus/urdf/self_loop.urdf): urdfdom accepts a link that is its own child,
// and the model builder recursed until the stack overflowed.
TEST(MultibodyModel, AJointLoopIsAnErrorNotARecursion) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>"
      "<joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
      "<joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"b\"/></joint>"
      "</robot>";
  // Each link once for drawing, no recursion either.
  const auto links = parse_urdf_geometry(xml, "loop.urdf");
  ASSERT_TRUE(links.has_value());
  EXPECT_EQ(links->size(), 2u);
  const Result<Model> m = parse_urdf(xml, "loop.urdf");
  ASSERT_FALSE(m.has_value());
  EXPECT_NE(m.error().message().find("link 'b' is reached twice"), std::string::npos)
      << m.error().to_string();
}

// Found by fuzz_urdf (corpus/urdf/format_directive.urdf): urdfdom quoted an unparsable vector
// component into a printf format, and '%n' in it aborted the process.
TEST(MultibodyModel, APercentSignOutsideAMeshFilenameIsRefusedWithItsLine) {
  const std::string xml =
      "<robot name=\"r\">\n<link name=\"a\">\n<inertial><origin xyz=\"0 %n%s 0\"/>"
      "<mass value=\"1\"/></inertial></link>\n</robot>";
  const Result<Model> m = parse_urdf(xml, "percent.urdf");
  ASSERT_FALSE(m.has_value());
  EXPECT_NE(m.error().message().find("'%' in attribute 'xyz' of <origin>"), std::string::npos)
      << m.error().to_string();
  EXPECT_EQ(m.error().context().front().line, 3) << m.error().to_string();
  const std::string mesh =
      "<robot name=\"r\"><link name=\"a\"><visual><geometry><mesh "
      "filename=\"package://x/my%20mesh.stl\"/></geometry></visual></link></robot>";
  EXPECT_TRUE(parse_urdf(mesh, "mesh.urdf").has_value());
}

std::string two_links(const std::string& joint_type, const std::string& inertial) {
  return "<robot name=\"r\"><link name=\"a\"/><joint name=\"j\" type=\"" + joint_type +
         "\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/>"
         "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint><link name=\"b\">" +
         inertial + "</link></robot>";
}

TEST(MultibodyModel, UnsupportedJointTypesAreNamed) {
  for (const char* type : {"floating", "planar"}) {
    const Result<Model> m = parse_urdf(two_links(type, ""), "t.urdf");
    ASSERT_FALSE(m.has_value()) << type;
    EXPECT_NE(m.error().message().find(type), std::string::npos) << m.error().to_string();
    EXPECT_NE(m.error().message().find("'j'"), std::string::npos) << m.error().to_string();
  }
}

TEST(MultibodyModel, BadInertialsAreRejected) {
  const Result<Model> zero_mass =
      parse_urdf(two_links("revolute",
                           "<inertial><mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" "
                           "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                 "t.urdf");
  ASSERT_FALSE(zero_mass.has_value());
  EXPECT_NE(zero_mass.error().message().find("mass"), std::string::npos);
  EXPECT_NE(zero_mass.error().message().find("'b'"), std::string::npos);
  const Result<Model> not_pd =
      parse_urdf(two_links("revolute",
                           "<inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"2\" ixz=\"0\" "
                           "iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>"),
                 "t.urdf");
  ASSERT_FALSE(not_pd.has_value());
  EXPECT_NE(not_pd.error().message().find("positive definite"), std::string::npos);
  // A link without <inertial> is massless and allowed.
  const Result<Model> massless = parse_urdf(two_links("prismatic", ""), "t.urdf");
  ASSERT_TRUE(massless.has_value());
  EXPECT_EQ(massless->total_mass(), 0.0);
  EXPECT_EQ(massless->joints[1].type, JointType::prismatic);
}

TEST(MultibodyModel, UnknownFrameSuggestsTheClosest) {
  const Model m = iiwa();
  const Result<FrameId> f = m.frame_id("contcat");
  ASSERT_FALSE(f.has_value());
  EXPECT_EQ(f.error().kind(), ErrorKind::not_found);
  EXPECT_NE(f.error().message().find("'contact'"), std::string::npos) << f.error().message();
}

TEST(MultibodyModel, ContinuousJointsAreUnbounded) {
  const Result<Model> m = parse_urdf(two_links("continuous", ""), "t.urdf");
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(std::isinf(m->upper_position_limit[0]));
  EXPECT_TRUE(std::isinf(m->lower_position_limit[0]));
}

TEST(MultibodyModel, MeshesAreNeverOpened) {
  const std::string xml =
      "<robot name=\"r\"><link name=\"a\"><visual><geometry><mesh "
      "filename=\"package://nowhere/x.stl\"/></geometry></visual></link></robot>";
  const Result<Model> m = parse_urdf(xml, "m.urdf");
  ASSERT_TRUE(m.has_value()) << m.error().to_string();
  EXPECT_EQ(m->nv, 0u);
}

}  // namespace
}  // namespace ffmpc::multibody::test
