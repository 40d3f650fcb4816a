// `bench --realtime` end to end on a short clip: the tactor thread runs on the real clock, so
// this asserts only what must hold whatever the timing: a complete, ordered edge log with never
// two lines on and everything off at the end. (Pulse-width accuracy is measured by the bench
// itself, not asserted here.)
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "fs/bench/bench.h"
#include "support/synthetic.h"

namespace fs::bench {
namespace {

TEST(BenchRealtime, EdgeLogIsCompleteOrderedAndEndsAllOff) {
  const auto path = std::filesystem::temp_directory_path() / "fs_realtime_test_clip.avi";
  {
    cv::VideoWriter writer(path.string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, {640, 480});
    ASSERT_TRUE(writer.isOpened());
    // Waving over a real photo with a red target: guidance cues every 500 ms.
    for (const cv::Mat& f : testing::MakeScene({.frames = 45, .target = true})) writer.write(f);
  }
  std::unique_ptr<Bench> bench;
  auto bench_made = Bench::Open({.video = path.string(), .preload = true}, {});
  ASSERT_TRUE(bench_made.ok()) << bench_made.status().message();
  bench = std::move(bench_made).value();
  ASSERT_TRUE(bench->Preload().ok());
  bench->RunRealtime();
  std::filesystem::remove(path);

  const auto edges = bench->edges();
  ASSERT_GE(edges.size(), 4u);
  int on = 0;
  for (size_t i = 0; i < edges.size(); ++i) {
    if (i > 0) {
      EXPECT_GE(edges[i].t_us, edges[i - 1].t_us);
    }
    on += edges[i].on ? 1 : -1;
    EXPECT_LE(on, 1) << "two tactors on at " << edges[i].t_us;
    EXPECT_GE(on, 0);
  }
  EXPECT_EQ(on, 0) << "a line was left on";
  const Bench::RealtimeStats rt = bench->Realtime();
  EXPECT_TRUE(rt.valid);
  EXPECT_GE(rt.pulses.pulses, 2);
}

}  // namespace
}  // namespace fs::bench
