// transport::to_cdr / from_cdr: the serialized samples the dds fuzz target decodes.
#include <gtest/gtest.h>

#include <vector>

#include "ffmpc/transport/channel.hpp"

namespace ffmpc::transport {
namespace {

JointCommand riccati_command() {
  JointCommand c;
  c.seq = 7;
  c.state_seq = 6;
  c.tau_ff = Eigen::VectorXd::LinSpaced(6, -1.0, 1.0);
  c.feedback = FeedbackState::q_v_force;
  c.force_axes = 4;
  c.gain = RowMajorMatrixXd::Random(6, 13);
  c.x_ref = Eigen::VectorXd::Random(13);
  c.position_ref = Eigen::Vector3d(0.6, 0.0, 0.1);
  c.normal_force_ref = 50.0;
  c.plan_iterations = 3;
  c.plan_kkt = 1e-5;
  return c;
}

TEST(TransportCdr, ACommandRoundTripsFieldByField) {
  const JointCommand c = riccati_command();
  const std::vector<unsigned char> bytes = to_cdr(c);
  ASSERT_GE(bytes.size(), 4u);
  EXPECT_EQ(bytes[0], 0x00);
  EXPECT_EQ(bytes[1], 0x01);  // CDR, little-endian
  JointCommand d;
  ASSERT_TRUE(from_cdr(bytes, d));
  EXPECT_EQ(d.version, c.version);
  EXPECT_EQ(d.seq, c.seq);
  EXPECT_EQ(d.state_seq, c.state_seq);
  EXPECT_EQ(d.tau_ff, c.tau_ff);
  EXPECT_EQ(d.feedback, c.feedback);
  EXPECT_EQ(d.force_axes, c.force_axes);
  EXPECT_EQ(d.gain, c.gain);  // row-major 6 x 13 again
  EXPECT_EQ(d.x_ref, c.x_ref);
  EXPECT_EQ(d.position_ref, c.position_ref);
  EXPECT_EQ(d.normal_force_ref, c.normal_force_ref);
  EXPECT_EQ(d.plan_iterations, c.plan_iterations);
  EXPECT_EQ(d.plan_kkt, c.plan_kkt);
}

TEST(TransportCdr, AStateRoundTrips) {
  RobotState s;
  s.seq = 12;
  s.awaits_command = true;
  s.rate_hz = 2000.0;
  s.run_cycles = 40;
  s.q = Eigen::VectorXd::Random(6);
  s.v = Eigen::VectorXd::Random(6);
  s.tau = Eigen::VectorXd::Random(6);
  s.contact_force = Eigen::VectorXd::LinSpaced(3, 0.0, 50.0);
  RobotState d;
  ASSERT_TRUE(from_cdr(to_cdr(s), d));
  EXPECT_EQ(d.seq, s.seq);
  EXPECT_EQ(d.awaits_command, s.awaits_command);
  EXPECT_EQ(d.rate_hz, s.rate_hz);
  EXPECT_EQ(d.run_cycles, s.run_cycles);
  EXPECT_EQ(d.q, s.q);
  EXPECT_EQ(d.v, s.v);
  EXPECT_EQ(d.tau, s.tau);
  EXPECT_EQ(d.contact_force, s.contact_force);
}

TEST(TransportCdr, MalformedBytesAreErrorsNamingTheType) {
  const std::vector<unsigned char> good = to_cdr(riccati_command());
  JointCommand d;
  // Every truncation: a sequence or field that no longer fits.
  for (std::size_t n = 0; n < good.size(); ++n) {
    const auto r = from_cdr(std::span(good.data(), n), d);
    ASSERT_FALSE(r) << n << " bytes";
    EXPECT_NE(r.error().message().find("malformed ffmpc::JointCommand sample"), std::string::npos)
        << r.error().message();
  }
  // XCDR2 and unknown encapsulations.
  for (unsigned char id : {0x06, 0x07, 0x02, 0x42}) {
    std::vector<unsigned char> other = good;
    other[1] = id;
    EXPECT_FALSE(from_cdr(other, d)) << int{id};
  }
  // A feedback state outside the enum.
  std::vector<unsigned char> wild = good;
  const std::size_t feedback_at = 4 + 40 + 8 * 6;  // header, fields before tau_ff's doubles
  wild[feedback_at] = 9;
  const auto r = from_cdr(wild, d);
  EXPECT_FALSE(r);
}

}  // namespace
}  // namespace ffmpc::transport
