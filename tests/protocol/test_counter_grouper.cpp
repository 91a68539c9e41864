// Grouping the IMUs' frames by sample counter: complete groups, lost frames, duplicates.
#include <gtest/gtest.h>

#include "armtrack/protocol/counter_grouper.hpp"

using namespace armtrack;
using namespace armtrack::protocol;

namespace {

ImuSample sample(std::uint32_t counter, std::uint8_t sensor) {
  ImuSample s;
  s.counter = counter;
  s.sensor_id = sensor;
  s.t = counter * 0.01;
  return s;
}

}  // namespace

TEST(CounterGrouper, OneImuGivesEverySampleAtOnce) {
  CounterGrouper g(1);
  for (std::uint32_t c = 0; c < 3; ++c) {
    const auto group = g.add(0, sample(c, 0));
    ASSERT_TRUE(group);
    EXPECT_TRUE(group->complete());
    EXPECT_EQ(group->counter, c);
  }
  EXPECT_FALSE(g.flush());
}

TEST(CounterGrouper, GroupIsClosedWhenEverySlotIsIn) {
  CounterGrouper g(2);
  EXPECT_FALSE(g.add(0, sample(7, 0)));
  const auto group = g.add(1, sample(7, 1));
  ASSERT_TRUE(group);
  EXPECT_TRUE(group->complete());
  EXPECT_EQ(group->counter, 7u);
  EXPECT_EQ(group->samples[1]->sensor_id, 1);
  EXPECT_FALSE(g.flush());
}

TEST(CounterGrouper, NewCounterClosesTheIncompleteGroup) {
  CounterGrouper g(3);
  EXPECT_FALSE(g.add(0, sample(5, 0)));
  EXPECT_FALSE(g.add(2, sample(5, 2)));  // sensor 1's frame of counter 5 was lost
  const auto group = g.add(0, sample(6, 0));
  ASSERT_TRUE(group);
  EXPECT_FALSE(group->complete());
  EXPECT_EQ(group->counter, 5u);
  EXPECT_TRUE(group->samples[0] && !group->samples[1] && group->samples[2]);
  EXPECT_DOUBLE_EQ(group->first().t, 0.05);
  const auto last = g.flush();  // the end of the stream closes counter 6
  ASSERT_TRUE(last);
  EXPECT_EQ(last->counter, 6u);
  EXPECT_FALSE(last->complete());
}

TEST(CounterGrouper, MissingFirstSlotLeavesFirstAtTheNextOne) {
  CounterGrouper g(2);
  EXPECT_FALSE(g.add(1, sample(3, 1)));
  const auto group = g.flush();
  ASSERT_TRUE(group);
  EXPECT_EQ(group->first().sensor_id, 1);
}

TEST(CounterGrouper, DuplicateReplacesAndIsCounted) {
  CounterGrouper g(2);
  EXPECT_FALSE(g.add(0, sample(1, 0)));
  ImuSample again = sample(1, 0);
  again.t = 99;
  EXPECT_FALSE(g.add(0, again));
  EXPECT_EQ(g.duplicates(), 1u);
  const auto group = g.add(1, sample(1, 1));
  ASSERT_TRUE(group);
  EXPECT_DOUBLE_EQ(group->samples[0]->t, 99);
}

TEST(CounterGrouper, RejectsBadSlots) {
  EXPECT_THROW(CounterGrouper(0), std::invalid_argument);
  EXPECT_THROW(CounterGrouper(kMaxSensors + 1), std::invalid_argument);
  CounterGrouper g(2);
  EXPECT_THROW(g.add(2, sample(0, 2)), std::out_of_range);
}
