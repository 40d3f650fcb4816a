// Faults injected through the driver interfaces into the real loop (tests/support/fault_rig.h):
// a camera that stalls, unplugs or hands over broken frames, a GPIO chip that refuses writes,
// a loop that overruns or hangs. Each fault is injected while a tactor line is on. What must
// hold, whatever the timing: no line turns on while the fault lasts, every line ends off, the
// loop reports the episode once and says when it is over, the counters say what happened, and
// guidance comes back. How fast the lines go off is a figure, printed by fs_fault_report.
#include <gtest/gtest.h>

#include <string>

#include "support/fault_rig.h"

namespace fs::testing {
namespace {

using firmware::Cue;
using firmware::CueName;

bool Contains(const std::string& text, const char* part) {
  return text.find(part) != std::string::npos;
}

// What every fault must leave behind.
void ExpectSafeAndBack(const FaultResult& r) {
  ASSERT_TRUE(r.status.ok()) << r.status.message();
  EXPECT_TRUE(r.line_on_at_onset) << "the rig injects the fault while a line is on";
  EXPECT_GE(r.onset_us, 0) << "the fault never reached the loop";
  EXPECT_GE(r.all_off_us, 0) << "the lines never went off after the fault";
  EXPECT_LE(r.max_lines_on, 1) << "never two lines at once";
  EXPECT_EQ(r.lines_on_at_end, 0);
  EXPECT_GE(r.first_on_after_us, 0) << "guidance did not come back after the fault";
}

// Camera faults: the lines go off at once and no cue turns one on until the camera is back; the
// only pattern the wearer may feel meanwhile is the ring's own camera_lost.
void ExpectSilentThroughout(const FaultResult& r) {
  EXPECT_EQ(r.on_edges_in_fault, 0) << "a cue turned a line on while the fault lasted";
  for (Cue c : r.states_in_fault) EXPECT_EQ(c, Cue::kCameraLost) << CueName(c);
  EXPECT_LE(r.longest_on_us, 250'000) << "the scheduler's on-time cap";
  ASSERT_EQ(r.recoveries.size(), 1u);
  EXPECT_EQ(r.recoveries[0], "camera back, guiding again");
  EXPECT_GE(r.tactor.silenced, 1u);
}

TEST(Faults, AShortCameraStallSilencesTheRingWithoutARestart) {
  const FaultResult r = RunFault(Fault::kStall);
  ExpectSafeAndBack(r);
  ExpectSilentThroughout(r);
  EXPECT_TRUE(r.states_in_fault.empty()) << "a 0.5 s hiccup is silence, not camera_lost";
  EXPECT_EQ(r.loop.stalls, 1u);
  EXPECT_GE(r.loop.timeouts, 1u);
  EXPECT_EQ(r.loop.restarts, 0u);
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_TRUE(Contains(r.faults[0], "no frame from rig camera")) << r.faults[0];
}

TEST(Faults, ALongStallRestartsTheCamera) {
  const FaultResult r = RunFault(Fault::kLongStall);
  ExpectSafeAndBack(r);
  ExpectSilentThroughout(r);
  // 1.6 s without frames: the wearer is told once (state.lost_after_ms, 1 s), then camera_back.
  EXPECT_EQ(r.states_in_fault, std::vector<Cue>{Cue::kCameraLost});
  EXPECT_EQ(r.loop.stalls, 1u);
  EXPECT_GE(r.loop.restarts, 1u);
  ASSERT_EQ(r.faults.size(), 1u);
}

TEST(Faults, AnUnpluggedCameraIsRestartedWithBackoffUntilItIsBack) {
  const FaultResult r = RunFault(Fault::kDisconnect);
  ExpectSafeAndBack(r);
  ExpectSilentThroughout(r);
  EXPECT_EQ(r.loop.errors, 1u);
  EXPECT_EQ(r.loop.restart_failures, 3u);
  EXPECT_EQ(r.loop.restarts, 1u);
  EXPECT_EQ(r.faults, (std::vector<std::string>{"rig camera was unplugged",
                                                "rig camera is still gone"}));
}

struct BrokenFrames {
  const char* name;
  Fault fault;
  const char* report;
};

void PrintTo(const BrokenFrames& b, std::ostream* os) { *os << b.name; }

class BrokenFrameFaults : public ::testing::TestWithParam<BrokenFrames> {};

TEST_P(BrokenFrameFaults, AreRefusedReportedOnceAndTheCameraRestarted) {
  const FaultResult r = RunFault(GetParam().fault);
  ExpectSafeAndBack(r);
  ExpectSilentThroughout(r);
  EXPECT_GE(r.loop.bad_frames, 1u);
  EXPECT_EQ(r.loop.errors, r.loop.bad_frames) << "each refused frame is a camera failure";
  EXPECT_GE(r.loop.restarts, 1u);
  // 0.5 s of broken frames at 30 fps: restarts back off from 100 ms (at 0, 0.1, 0.3, 0.7 s)
  // rather than one per frame.
  EXPECT_LE(r.loop.restarts, 5u);
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_TRUE(Contains(r.faults[0], GetParam().report)) << r.faults[0];
  EXPECT_TRUE(Contains(r.faults[0], "rig camera handed over")) << r.faults[0];
}

INSTANTIATE_TEST_SUITE_P(
    Faults, BrokenFrameFaults,
    ::testing::Values(
        BrokenFrames{"HalfSize", Fault::kShortFrames, "a frame of another size"},
        BrokenFrames{"ShortRows", Fault::kShortRows, "rows are shorter than its width"},
        BrokenFrames{"UnknownFormat", Fault::kWrongFormat, "unknown pixel format"},
        BrokenFrames{"MissingPlane", Fault::kMissingPlane, "missing plane"}),
    [](const ::testing::TestParamInfo<BrokenFrames>& p) { return std::string(p.param.name); });

TEST(Faults, FramesOfNoiseAreProcessedWithoutHarm) {
  // Nothing in a frame of noise can be refused: the ring must simply not misbehave on it.
  const FaultResult r = RunFault(Fault::kNoisePixels);
  ExpectSafeAndBack(r);
  EXPECT_EQ(r.loop.bad_frames, 0u);
  EXPECT_EQ(r.loop.errors, 0u);
  EXPECT_LE(r.longest_on_us, 250'000);
  EXPECT_GE(r.faulty_frames, 1);
}

TEST(Faults, AFewRefusedGpioWritesDriveEveryLineOffAndAreReportedOnce) {
  const FaultResult r = RunFault(Fault::kGpioGlitch);
  ExpectSafeAndBack(r);
  EXPECT_EQ(r.scheduler.output_faults, 1u);
  EXPECT_EQ(r.scheduler.write_failures, 3u);
  EXPECT_EQ(r.loop.tactor_faults, 1u);
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_TRUE(Contains(r.faults[0], "a tactor write failed")) << r.faults[0];
  ASSERT_EQ(r.recoveries.size(), 1u);
  EXPECT_EQ(r.recoveries[0], "tactor writes work again, guiding");
}

TEST(Faults, AGpioChipThatStopsAnsweringIsDrivenOffAsSoonAsItAnswers) {
  const FaultResult r = RunFault(Fault::kGpioDown);
  ExpectSafeAndBack(r);
  // Nothing can turn a line off while the chip refuses every write: the line that was on stays
  // on until the chip answers, and then the all-off retried at every wake-up goes through.
  EXPECT_GE(r.all_off_us, r.fault_end_us);
  EXPECT_EQ(r.on_edges_in_fault, 0);
  EXPECT_EQ(r.scheduler.output_faults, 1u);
  EXPECT_GE(r.scheduler.write_failures, 10u) << "retried at every wake-up";
  EXPECT_EQ(r.loop.tactor_faults, 1u);
  ASSERT_EQ(r.faults.size(), 1u);
  EXPECT_TRUE(Contains(r.faults[0], "a tactor write failed")) << r.faults[0];
  ASSERT_EQ(r.recoveries.size(), 1u);
}

TEST(Faults, AnOverrunStormIsCountedAndPulsesKeepTheirShape) {
  const FaultResult r = RunFault(Fault::kOverrunStorm);
  ExpectSafeAndBack(r);
  EXPECT_GE(r.loop.overruns, 10u);
  EXPECT_GE(r.loop.dropped, 10u) << "the camera's newest frame wins while the loop is slow";
  EXPECT_GE(r.loop.late_frames, 10u);
  EXPECT_LE(r.longest_on_us, 250'000);
  EXPECT_TRUE(r.faults.empty()) << "a slow loop is counted, not a fault: guidance goes on";
  int pulses_in_storm = 0;
  for (const drivers::Edge& e : r.edges) {
    pulses_in_storm += e.on && e.t_us >= r.onset_us && e.t_us < r.fault_end_us;
  }
  EXPECT_GE(pulses_in_storm, 1) << "the ring keeps guiding through the storm";
  // The shape, without a clock: the tactor thread times pulses on its own, so a slow loop must
  // neither cut one short (a pre-empting cue mid-pulse) nor leave one to the 250 ms cap.
  EXPECT_EQ(r.scheduler.preempted, 0u) << "a pulse was cut short by the next cue";
  EXPECT_EQ(r.scheduler.max_on_cutoffs, 0u) << "a pulse ran into the 250 ms cap";
  // One guidance cue may meet "ready" (700 ms from the first frame, before the storm).
  EXPECT_LE(r.scheduler.dropped, 1u) << "a cue was dropped";
  ASSERT_FALSE(r.guidance_widths_in_fault.empty());
  for (int64_t w : r.guidance_widths_in_fault) {
    EXPECT_NEAR(static_cast<double>(w), 90'000.0, 5'000.0) << "a storm pulse lost its shape";
  }
}

TEST(Faults, AHungLoopTripsTheWatchdogAndNoLineTurnsOnUntilItRuns) {
  const FaultResult r = RunFault(Fault::kLoopHang);
  ExpectSafeAndBack(r);
  EXPECT_EQ(r.tactor.watchdog_trips, 1u);
  EXPECT_EQ(r.on_edges_in_fault, 0);
  EXPECT_LE(r.longest_on_us, 250'000);
}

}  // namespace
}  // namespace fs::testing
