// WriterGate: the one writer a node follows, per writer's GUID (publication handle).
#include "ffmpc/transport/writer_gate.hpp"

#include <gtest/gtest.h>

namespace ffmpc::transport {
namespace {

using V = WriterGate::Verdict;

LivelinessCounts alive(std::uint32_t n) {
  LivelinessCounts c;
  c.alive = n;
  return c;
}

TEST(WriterGate, FollowsTheFirstAcceptedWriterAndIgnoresASecondOne) {
  WriterGate gate;
  EXPECT_EQ(gate.check(7), V::new_writer);
  gate.follow(7);
  EXPECT_EQ(gate.check(7), V::followed);
  EXPECT_EQ(gate.check(9), V::ignored);
  EXPECT_EQ(gate.check(9), V::ignored_again);
  EXPECT_EQ(gate.check(7), V::followed);
  EXPECT_EQ(gate.ignored_samples(), 2u);
  // The second writer's departure leaves the followed one followed.
  gate.departed(9);
  gate.update(alive(1));
  EXPECT_FALSE(gate.followed_gone());
  EXPECT_EQ(gate.check(9), V::ignored_again);
}

TEST(WriterGate, ARestartedPeerIsFollowedOnceTheOldWriterIsGone) {
  // The followed writer departed (its lease expired, or it was deleted), whatever departed with
  // it; or no writer is alive.
  for (int how = 0; how < 3; ++how) {
    WriterGate gate;
    gate.follow(7);
    EXPECT_EQ(gate.check(8), V::ignored);
    if (how == 0) gate.departed(7);
    if (how == 1) {
      gate.departed(7);
      gate.departed(9);
    }
    gate.update(alive(how == 2 ? 0 : 1));
    EXPECT_TRUE(gate.followed_gone()) << how;
    EXPECT_EQ(gate.check(8), V::new_writer);
    gate.follow(8);
    EXPECT_EQ(gate.check(8), V::followed);
    EXPECT_EQ(gate.check(7), V::ignored);
  }
}

}  // namespace
}  // namespace ffmpc::transport
