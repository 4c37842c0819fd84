// The world model under its two threads: perception updates at 30 Hz while
// control runs at 1 kHz, for DSAVOID_SOAK_SECONDS of wall time (3 s by
// default; the soak variant of issue 9 is DSAVOID_SOAK_SECONDS=10). The
// control thread must never allocate, must see obstacle sets in order, and
// its worst step latency is reported. Built twice: normally, and with
// ThreadSanitizer (world_model_concurrency_tsan, cmake/stages.cmake).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "common/allocation_counter.h"
#include "dsavoid/library/world_model.h"
#include "library/synthetic_scene.h"

namespace dsavoid {
namespace {

using Clock = std::chrono::steady_clock;
using testing_scene::MovingSphere;
using testing_scene::Observe;

double SoakSeconds() {
  const char* value = std::getenv("DSAVOID_SOAK_SECONDS");
  const double seconds = value != nullptr ? std::atof(value) : 3.0;
  return seconds > 0.0 ? seconds : 3.0;
}

TEST(WorldModelConcurrencyTest, ControlAt1kHzWhilePerceptionAt30Hz) {
  const double duration = SoakSeconds();
  WorldModel model;
  // Ten balls circling around the robot's path, one passing close by.
  std::vector<MovingSphere> spheres;
  for (int k = 0; k < 10; ++k) {
    spheres.push_back({Vec<3>(0.8 + 0.25 * k, -0.6 + 0.12 * k, 0.1 * (k % 3)),
                       Vec<3>(-0.02 * k, 0.05 * (k % 4), 0.0), 0.06});
  }
  std::atomic<bool> stop{false};
  std::atomic<int> frames{0};

  std::thread perception([&] {
    std::mt19937 rng(9);
    const Clock::time_point start = Clock::now();
    for (int k = 0; !stop.load(std::memory_order_relaxed); ++k) {
      const double t = k / 30.0;
      std::vector<ObservedObject> observations;
      for (int i = 0; i < static_cast<int>(spheres.size()); ++i) {
        if ((k + i) % 17 == 0) continue;  // a missed detection now and then
        observations.push_back(Observe(spheres[i], t, 0.003, &rng));
      }
      model.Update(observations, t);
      frames.fetch_add(1, std::memory_order_relaxed);
      std::this_thread::sleep_until(
          start +
          std::chrono::microseconds(static_cast<long>((k + 1) * 1e6 / 30.0)));
    }
  });

  // Control on this thread: 1 kHz, a point moving to an attractor.
  const Vec<3> attractor(2.5, 0.0, 0.0);
  Vec<3> x(0.0, 0.0, 0.05);
  long steps = 0, switches = 0, backwards = 0, non_finite = 0;
  double worst_us = 0.0, world_time = -1.0;
  std::vector<double> latencies_us;
  latencies_us.reserve(static_cast<size_t>(duration * 1000.0) + 100);
  const Clock::time_point start = Clock::now();
  g_allocations = 0;
  g_counting = true;
  for (Clock::time_point next = start;
       Clock::now() - start < std::chrono::duration<double>(duration);
       next += std::chrono::microseconds(1000)) {
    const Clock::time_point begin = Clock::now();
    const double t = std::chrono::duration<double>(begin - start).count();
    const Vec<3> f = 0.5 * (attractor - x);
    const ControlStep step = model.ModulatedVelocity(x, f, t);
    const WorldQuery query = model.Query(x);
    const double us =
        std::chrono::duration<double, std::micro>(Clock::now() - begin).count();
    latencies_us.push_back(us);  // reserved: no allocation
    worst_us = std::max(worst_us, us);
    if (step.new_world) ++switches;
    if (step.num_obstacles > 0 && step.world_time < world_time) ++backwards;
    if (step.num_obstacles > 0) world_time = step.world_time;
    if (!step.modulated.velocity.allFinite() || std::isnan(query.gamma_min)) {
      ++non_finite;
    }
    x += 1e-3 * step.modulated.velocity;
    if ((attractor - x).norm() < 0.05) x = Vec<3>(0.0, 0.0, 0.05);
    ++steps;
    std::this_thread::sleep_until(next + std::chrono::microseconds(1000));
  }
  g_counting = false;
  const long allocations = g_allocations;
  stop.store(true);
  perception.join();

  std::sort(latencies_us.begin(), latencies_us.end());
  const double p99 = latencies_us[latencies_us.size() * 99 / 100];
  const double median = latencies_us[latencies_us.size() / 2];
  std::printf(
      "[ control  ] %.1f s: %ld steps, %d frames, %ld world switches; step "
      "latency median %.1f us, p99 %.1f us, worst %.1f us\n",
      duration, steps, frames.load(), switches, median, p99, worst_us);
  RecordProperty("worst_step_us", std::to_string(worst_us));
  RecordProperty("p99_step_us", std::to_string(p99));

  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(non_finite, 0);
  // Wall-clock rates on a shared machine: only coarse bounds.
  EXPECT_GT(steps, static_cast<long>(duration * 1000.0 * 0.5));
  EXPECT_GT(frames.load(), static_cast<int>(duration * 30.0 * 0.5));
  EXPECT_GT(switches, static_cast<long>(duration * 30.0 * 0.3));
  EXPECT_EQ(model.quasi_static_summary().steps, steps);
}

}  // namespace
}  // namespace dsavoid
