// Live-mode pacing (io/pacer.hpp), the frame window and pacing speed of the dataset
// sources (io/playback.hpp), and the environment expansion of paths (io/env.hpp).
#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "rgbdflow/io/env.hpp"
#include "rgbdflow/io/pacer.hpp"
#include "rgbdflow/io/playback.hpp"

namespace {

using rgbdflow::io::Playback;
using rgbdflow::io::PlaybackOptions;

TEST(Pacer, FrameIsDueAtItsStampOffsetOverSpeed) {
  using namespace std::chrono;
  rgbdflow::io::Pacer p({/*speed=*/0.5});  // half speed: 1 s of data takes 2 s
  const auto t0 = rgbdflow::io::Pacer::Clock::now();
  EXPECT_EQ(p.due_in(100.0, t0), nanoseconds(0)) << "the first frame anchors the schedule";
  EXPECT_EQ(p.due_in(100.1, t0), milliseconds(200));
  EXPECT_EQ(p.due_in(100.1, t0 + milliseconds(150)), milliseconds(50));
  EXPECT_EQ(p.due_in(100.1, t0 + milliseconds(250)), milliseconds(-50)) << "late: due already";
  EXPECT_EQ(p.due_in(101.0, t0), seconds(2)) << "gaps in the stamps are kept";
  EXPECT_FALSE(rgbdflow::io::Pacer({0.0}).enabled());
}

TEST(Pacer, WaitSleepsAtMostMaxSleepAndNeverEmitsEarly) {
  using namespace std::chrono;
  rgbdflow::io::Pacer p({/*speed=*/1.0, milliseconds(1)});
  const auto t0 = steady_clock::now();
  ASSERT_TRUE(p.wait(0.0));
  int polls = 0;
  auto first_call = steady_clock::duration::zero();
  for (;;) {
    const auto before = steady_clock::now();
    const bool due = p.wait(0.030);
    if (polls == 0) first_call = steady_clock::now() - before;
    if (due) break;
    ++polls;
    ASSERT_LT(steady_clock::now() - t0, seconds(5));
  }
  const auto elapsed = steady_clock::now() - t0;
  EXPECT_GE(elapsed, milliseconds(30)) << "a frame never leaves before its due time";
  // Cut into sleeps of at most 1 ms: the 30 ms are not slept in one call. On loaded cores
  // one 1 ms sleep can overshoot past the due time; then the first call is the last.
  if (first_call < milliseconds(25)) {
    EXPECT_GE(polls, 2) << "the wait is cut into short sleeps";
  }
  EXPECT_TRUE(rgbdflow::io::Pacer({0.0}).wait(1e9)) << "pacing off: always due";
}

std::vector<std::size_t> indices(Playback& p) {
  std::vector<std::size_t> out;
  while (!p.done()) out.push_back(p.take());
  return out;
}

TEST(Playback, WindowIsStartPlusMaxFramesWithinWhatIsAvailable) {
  const auto stamp = [](std::size_t i) { return 0.1 * static_cast<double>(i); };
  Playback all({}, 5, stamp);
  EXPECT_EQ(all.total(), 5u);
  EXPECT_EQ(indices(all), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(all.total(), 0u);
  Playback window({/*start=*/1, /*max_frames=*/2}, 5, stamp);
  EXPECT_EQ(window.next(), 1u);
  EXPECT_EQ(indices(window), (std::vector<std::size_t>{1, 2}));
  Playback tail({/*start=*/3, /*max_frames=*/10}, 5, stamp);
  EXPECT_EQ(indices(tail), (std::vector<std::size_t>{3, 4}));
  Playback beyond({/*start=*/7}, 5, stamp);
  EXPECT_TRUE(beyond.done());
  EXPECT_EQ(beyond.total(), 0u);
}

TEST(Playback, SpeedIsRateOverTheWindowsMeanFrameRate) {
  // Stamps at 10 Hz with a gap: 0, 0.1, 0.2, 0.5; window frames 1..3 span 0.4 s in 2 steps.
  const std::vector<double> t{0, 0.1, 0.2, 0.5};
  const auto stamp = [&](std::size_t i) { return t[i]; };
  Playback p({/*start=*/1, /*max_frames=*/0, /*rate_hz=*/20}, t.size(), stamp);
  EXPECT_DOUBLE_EQ(p.speed(), 20 * 0.4 / 2);  // 4 data seconds per wall second
  Playback off({0, 0, 0}, t.size(), stamp);
  EXPECT_EQ(off.speed(), 0);
  EXPECT_TRUE(off.due(1e9)) << "not paced: always due";
  Playback one({/*start=*/3, 0, /*rate_hz=*/20}, t.size(), stamp);
  EXPECT_EQ(one.speed(), 0) << "a single frame has no rate to keep";
  EXPECT_TRUE(off.late_warning().empty());
}

TEST(Playback, PacedFramesAreNotDueBeforeTheirTime) {
  using namespace std::chrono;
  // 30 frames/s of data at rate 30: frame 1 is due 33 ms after frame 0.
  Playback p({0, 0, /*rate_hz=*/30}, 2, [](std::size_t i) { return static_cast<double>(i) / 30; });
  const auto t0 = steady_clock::now();
  ASSERT_TRUE(p.due(0.0));
  p.take();
  while (!p.due(1.0 / 30)) ASSERT_LT(steady_clock::now() - t0, seconds(5));
  EXPECT_GE(steady_clock::now() - t0, milliseconds(33));
  EXPECT_TRUE(p.late_warning().empty());
}

// late: skip passes over the frames whose successor is already due when the source is
// asked for one (the graph was slower than the source), and counts them; late: wait
// emits every frame, late.
TEST(Playback, LateSkipPassesOverFramesWhoseSuccessorIsDue) {
  using namespace std::chrono;
  const auto stamp = [](std::size_t i) { return static_cast<double>(i) / 30; };
  for (const auto late : {PlaybackOptions::Late::kSkip, PlaybackOptions::Late::kWait}) {
    PlaybackOptions o;
    o.rate_hz = 30;
    o.late = late;
    Playback p(o, 20, stamp);
    ASSERT_TRUE(p.due(0.0));  // anchors the schedule
    EXPECT_EQ(p.take(), 0u);
    std::this_thread::sleep_for(milliseconds(120));  // frames 1-3 (33, 67, 100 ms) fall due
    ASSERT_TRUE(p.due(stamp(p.next())));
    const std::size_t i = p.take();
    if (late == PlaybackOptions::Late::kSkip) {
      EXPECT_GE(i, 3u) << "the newest due frame";
      EXPECT_EQ(p.skipped(), i - 1) << "frames 1 .. i-1 passed over";
      EXPECT_EQ(p.expected(), 20u - p.skipped());
      EXPECT_NE(p.late_warning().find("skipped"), std::string::npos) << p.late_warning();
    } else {
      EXPECT_EQ(i, 1u);
      EXPECT_EQ(p.skipped(), 0u);
      EXPECT_EQ(p.expected(), 20u);
    }
  }
  // Not paced: nothing is ever late.
  PlaybackOptions o;
  o.late = PlaybackOptions::Late::kSkip;
  Playback off(o, 5, stamp);
  EXPECT_EQ(indices(off), (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_EQ(off.skipped(), 0u);
}

TEST(ExpandEnv, VariablesFallbacksAndUnclosedBraces) {
  ::setenv("RGBDFLOW_ENV_TEST", "/data", 1);
  ::unsetenv("RGBDFLOW_ENV_UNSET");
  using rgbdflow::io::expand_env;
  EXPECT_EQ(expand_env("${RGBDFLOW_ENV_TEST}/kitchen-50"), "/data/kitchen-50");
  EXPECT_EQ(expand_env("${RGBDFLOW_ENV_TEST:-/other}/x"), "/data/x");
  EXPECT_EQ(expand_env("${RGBDFLOW_ENV_UNSET:-../shared/data}/x"), "../shared/data/x");
  EXPECT_EQ(expand_env("${RGBDFLOW_ENV_UNSET}/x"), "/x");
  EXPECT_EQ(expand_env("plain/${unclosed"), "plain/${unclosed");
  ::setenv("RGBDFLOW_ENV_UNSET", "", 1);
  EXPECT_EQ(expand_env("${RGBDFLOW_ENV_UNSET:-fb}"), "fb") << "empty counts as unset";
}

}  // namespace
