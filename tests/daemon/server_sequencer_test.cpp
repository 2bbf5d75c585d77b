// Unit tests for server/sequencer.hpp.
#include "server/sequencer.hpp"

#include <gtest/gtest.h>

using pdr::server::Sequencer;
using Verdict = Sequencer<int>::Verdict;

namespace {

constexpr std::uint64_t kJump = 1000;  // max_jump for every test but the one about it

// Offers `seq` as an unreliable (UDP) batch whose payload is the seq itself.
std::vector<int> offer(Sequencer<int>& s, std::uint64_t seq, Verdict expected, bool reliable = false) {
  std::vector<int> ready;
  EXPECT_EQ(s.offer(seq, static_cast<int>(seq), reliable, ready), expected) << "seq " << seq;
  return ready;
}

}  // namespace

TEST(ServerSequencerTest, InOrderBatchesPassStraightThrough) {
  Sequencer<int> s(4, kJump);
  EXPECT_EQ(offer(s, 10, Verdict::released), std::vector<int>{10});  // starts wherever the phone starts
  EXPECT_EQ(offer(s, 11, Verdict::released), std::vector<int>{11});
  EXPECT_EQ(s.next_seq(), 12u);
  EXPECT_EQ(s.counters().lost, 0u);
}

TEST(ServerSequencerTest, ReorderedBatchesComeOutInOrder) {
  Sequencer<int> s(4, kJump);
  offer(s, 0, Verdict::released);
  EXPECT_TRUE(offer(s, 2, Verdict::held).empty());
  EXPECT_TRUE(offer(s, 3, Verdict::held).empty());
  EXPECT_EQ(offer(s, 1, Verdict::released), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(s.counters().reordered, 2u);
  EXPECT_EQ(s.counters().lost, 0u);
  EXPECT_EQ(s.held(), 0u);
}

TEST(ServerSequencerTest, AReleasedBatchIsADuplicateAndAHeldOneIsHeldAgain) {
  Sequencer<int> s(4, kJump);
  offer(s, 0, Verdict::released);
  offer(s, 0, Verdict::duplicate);
  offer(s, 2, Verdict::held);
  // Not a duplicate: it is not processed yet, so it must not be acknowledged as done.
  offer(s, 2, Verdict::held_again);
  EXPECT_EQ(s.counters().duplicates, 1u);
  EXPECT_EQ(offer(s, 1, Verdict::released), (std::vector<int>{1, 2}));
  offer(s, 2, Verdict::duplicate);
}

TEST(ServerSequencerTest, ASeqTooFarAheadIsRefusedAndChangesNothing) {
  Sequencer<int> s(4, 10);
  offer(s, 0, Verdict::released);
  offer(s, 1, Verdict::released);
  offer(s, std::uint64_t{1} << 63, Verdict::refused, true);
  offer(s, 13, Verdict::refused, true);  // 11 past the next expected (2)
  offer(s, 13, Verdict::refused);
  EXPECT_EQ(offer(s, 2, Verdict::released, true), std::vector<int>{2});
  EXPECT_EQ(offer(s, 13, Verdict::released, true), std::vector<int>{13});  // 10 past 3: taken
  EXPECT_EQ(s.counters().lost, 10u);
  EXPECT_EQ(s.next_seq(), 14u);
}

TEST(ServerSequencerTest, AGapIsGivenUpWhenTheWindowFills) {
  Sequencer<int> s(3, kJump);
  offer(s, 0, Verdict::released);
  offer(s, 2, Verdict::held);
  offer(s, 3, Verdict::held);
  // The third held batch fills the window: 1 is lost, 2..4 go.
  EXPECT_EQ(offer(s, 4, Verdict::held), (std::vector<int>{2, 3, 4}));
  EXPECT_EQ(s.counters().lost, 1u);
  offer(s, 1, Verdict::duplicate);  // too late now
  EXPECT_EQ(s.next_seq(), 5u);
}

TEST(ServerSequencerTest, AReliableTransportSkipsAGapAtOnce) {
  Sequencer<int> s(8, kJump);
  offer(s, 0, Verdict::released);
  offer(s, 3, Verdict::held);  // over UDP
  // The phone switched to WebSocket and continues at 5: 1, 2 and 4 are lost, 3 goes first.
  EXPECT_EQ(offer(s, 5, Verdict::released, true), (std::vector<int>{3, 5}));
  EXPECT_EQ(s.counters().lost, 3u);
}

TEST(ServerSequencerTest, FlushReleasesEverythingHeldAndCountsTheGaps) {
  Sequencer<int> s(16, kJump);
  offer(s, 0, Verdict::released);
  offer(s, 3, Verdict::held);
  offer(s, 7, Verdict::held);
  std::vector<int> ready;
  s.flush(ready);
  EXPECT_EQ(ready, (std::vector<int>{3, 7}));
  EXPECT_EQ(s.counters().lost, 5u);  // 1, 2, 4, 5, 6
  EXPECT_EQ(s.next_seq(), 8u);
}

TEST(ServerSequencerTest, ResumeTreatsOlderBatchesAsDuplicates) {
  Sequencer<int> s(4, kJump);
  s.resume_at(100, {40, 2, 3, 1});
  offer(s, 99, Verdict::duplicate);
  EXPECT_EQ(offer(s, 100, Verdict::released), std::vector<int>{100});
  EXPECT_EQ(s.counters().released, 41u);  // the counters go on from the saved ones
  EXPECT_EQ(s.counters().duplicates, 3u);
}
