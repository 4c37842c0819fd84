// The triple buffer that hands obstacle sets to the control thread.

#include "dsavoid/core/modulator_buffer.h"

#include <atomic>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/core/sphere.h"

namespace dsavoid {
namespace {

// `count` unit spheres in 3-D on the line y = tag (so a set's tag can be
// read back from any of its obstacles).
std::vector<Obstacle<3>> TaggedSet(int count, int tag) {
  std::vector<Obstacle<3>> obstacles;
  for (int k = 0; k < count; ++k) {
    Obstacle<3> obstacle(std::make_unique<Sphere>(3, 0.5));
    obstacle.SetPose(Vec<3>(3.0 * k, tag, 0.0), Mat<3>::Identity());
    obstacles.push_back(std::move(obstacle));
  }
  return obstacles;
}

int TagOf(const Modulator<3>& modulator) {
  if (modulator.num_obstacles() == 0) return -1;
  return static_cast<int>(std::lround(modulator.obstacle(0).center().y()));
}

TEST(ModulatorBufferTest, StartsWithTheInitialSet) {
  ModulatorBuffer<3> buffer{Modulator<3>(TaggedSet(2, 7))};
  EXPECT_EQ(buffer.current().num_obstacles(), 2);
  bool changed = true;
  const Modulator<3>& m = buffer.Acquire(&changed);
  EXPECT_FALSE(changed);
  EXPECT_EQ(TagOf(m), 7);
  EXPECT_EQ(buffer.acquired(), 0u);
}

TEST(ModulatorBufferTest, AcquireSwitchesOnceToTheNewestSet) {
  ModulatorBuffer<3> buffer{Modulator<3>({})};
  EXPECT_EQ(buffer.current().num_obstacles(), 0);
  buffer.Publish(Modulator<3>(TaggedSet(1, 1)));
  buffer.Publish(
      Modulator<3>(TaggedSet(4, 2)));  // published before the consumer looked
  bool changed = false;
  EXPECT_EQ(TagOf(buffer.Acquire(&changed)), 2);
  EXPECT_TRUE(changed);
  EXPECT_EQ(buffer.current().num_obstacles(), 4);
  EXPECT_EQ(TagOf(buffer.Acquire(&changed)), 2);
  EXPECT_FALSE(changed);
  EXPECT_EQ(buffer.acquired(), 1u);
  // Every slot is reused: many rounds of publish and acquire.
  for (int i = 3; i < 20; ++i) {
    buffer.Publish(Modulator<3>(TaggedSet(1 + i % 5, i)));
    EXPECT_EQ(TagOf(buffer.Acquire(&changed)), i);
    EXPECT_TRUE(changed);
    EXPECT_EQ(buffer.current().num_obstacles(), 1 + i % 5);
  }
}

TEST(ModulatorBufferTest, BadSetIsNotPublished) {
  ModulatorBuffer<3> buffer{Modulator<3>(TaggedSet(1, 3))};
  ModulationOptions bad;
  bad.relevance_threshold = -1.0;
  EXPECT_THROW(buffer.Publish(Modulator<3>(TaggedSet(2, 4), bad)),
               std::invalid_argument);
  bool changed = true;
  EXPECT_EQ(TagOf(buffer.Acquire(&changed)), 3);
  EXPECT_FALSE(changed);
}

// A producer publishes sets of varying size as fast as it can while the
// consumer evaluates the field: the consumer sees whole sets only (all
// obstacles of one tag), tags never go back, and it allocates nothing.
TEST(ModulatorBufferTest, ConsumerSeesWholeSetsAndAllocatesNothing) {
  constexpr int kSets = 3000;
  ModulatorBuffer<3> buffer{Modulator<3>(TaggedSet(1, 0))};
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (int i = 1; i <= kSets; ++i)
      buffer.Publish(Modulator<3>(TaggedSet(1 + i % 9, i)));
    done.store(true);
  });

  long allocations = 0;
  long torn = 0;
  long backwards = 0;
  long evaluations = 0;
  int last_tag = 0;
  const Vec<3> f(-1.0, 0.0, 0.0);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (bool finished = false; !finished;) {
    finished = done.load();  // one more round after the producer is done
    const Modulator<3>& m = buffer.Acquire();
    const int tag = TagOf(m);
    for (int k = 0; k < m.num_obstacles(); ++k) {
      if (std::lround(m.obstacle(k).center().y()) != tag) ++torn;
    }
    if (tag < last_tag) ++backwards;
    last_tag = tag;
    sink += m.Modulate(Vec<3>(-2.0, tag + 0.3, 0.1), f).velocity.x();
    ++evaluations;
  }
  g_counting = false;
  allocations = g_allocations;
  producer.join();

  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(torn, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(last_tag, kSets);  // the last set is always seen
  EXPECT_GT(evaluations, 0);
  EXPECT_GE(buffer.acquired(), 1u);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
}  // namespace dsavoid
