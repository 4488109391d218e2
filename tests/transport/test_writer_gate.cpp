// WriterGate: the one writer a node follows, per writer's GUID (publication handle).
#include "ffmpc/transport/writer_gate.hpp"

#include <gtest/gtest.h>

namespace ffmpc::transport {
namespace {

using V = WriterGate::Verdict;

LivelinessCounts counts(std::uint32_t alive, std::int32_t alive_change,
                        std::int32_t not_alive_change, std::uint64_t last) {
  LivelinessCounts c;
  c.alive = alive;
  c.alive_change = alive_change;
  c.not_alive_change = not_alive_change;
  c.last_writer = last;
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
  // The second writer's liveliness changing leaves the followed one followed.
  gate.update(counts(1, -1, 1, 9));
  EXPECT_EQ(gate.check(9), V::ignored_again);
}

TEST(WriterGate, ARestartedPeerIsFollowedOnceTheOldWriterIsGone) {
  for (const LivelinessCounts gone :
       {counts(1, -1, 1, 7), counts(1, -1, 0, 7), counts(0, -1, 1, 9)}) {
    WriterGate gate;
    gate.follow(7);
    EXPECT_EQ(gate.check(8), V::ignored);
    gate.update(gone);
    EXPECT_TRUE(gate.followed_gone());
    EXPECT_EQ(gate.check(8), V::new_writer);
    gate.follow(8);
    EXPECT_EQ(gate.check(8), V::followed);
    EXPECT_EQ(gate.check(7), V::ignored);
  }
}

}  // namespace
}  // namespace ffmpc::transport
