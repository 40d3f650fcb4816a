// Zero heap allocations per frame in the hot loop, counted at the malloc boundary of the whole
// process (support/heap_guard.cc interposes every malloc-family function).
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "fs/firmware/bench.h"
#include "fs/vision/analyzer.h"
#include "support/heap_guard.h"
#include "support/synthetic.h"
#include "support/test_images.h"

namespace fs {
namespace {

TEST(HeapGuard, CountsAllocationsFromNewAndFromLibraries) {
  testing::ArmHeapGuard();
  auto* v = new std::vector<int>(100);
  delete v;
  std::string s(1000, 'x');
  EXPECT_GE(testing::DisarmHeapGuard(), 4);  // new, vector storage, string, and their frees
}

TEST(HotLoop, FrameAnalyzerAllocatesNothingOverManySteadyStateFrames) {
  const std::vector<cv::Mat> scene = testing::MakeScene({.frames = 40});
  std::vector<testing::I420Frame> frames;
  for (const cv::Mat& f : scene) frames.push_back(testing::ToI420(f));
  const vision::AnalyzerParams params;
  std::vector<std::byte> memory(vision::FrameAnalyzer::BytesNeeded(640, 480, params));
  vision::Arena arena(memory);
  vision::FrameAnalyzer analyzer;
  ASSERT_EQ(analyzer.Init(640, 480, params, arena), vision::InitError::kNone);
  for (int i = 0; i < 20; ++i) (void)analyzer.Process(frames[i].view, i * 33333);

  constexpr int kFrames = 2000;
  int tracked = 0;
  testing::ArmHeapGuard();
  for (int i = 0; i < kFrames; ++i) {
    const vision::FrameAnalysis a = analyzer.Process(frames[i % frames.size()].view, i * 33333);
    tracked += a.tool.has_tool();
  }
  EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "allocations in " << kFrames << " frames";
  EXPECT_GT(tracked, 0);  // the loop did real work
}

class BenchHotLoop : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = std::filesystem::temp_directory_path() / "fs_heap_test_clip.avi";
    cv::VideoWriter writer(path_.string(), cv::CAP_OPENCV_MJPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 30, {640, 480});
    ASSERT_TRUE(writer.isOpened());
    for (const cv::Mat& f : testing::MakeScene({.frames = 30})) writer.write(f);
  }
  void TearDown() override { std::filesystem::remove(path_); }
  std::filesystem::path path_;
};

TEST_F(BenchHotLoop, PreloadedRepeatAllocatesNothingWhateverTheRepeatCount) {
  std::unique_ptr<firmware::Bench> bench;
  ASSERT_TRUE(firmware::Bench::Open({.video = path_.string(), .preload = true}, {}, bench).ok());
  ASSERT_TRUE(bench->Preload().ok());
  ASSERT_EQ(bench->records().size(), 30u);
  for (int repeat : {1, 10}) {
    testing::ArmHeapGuard();
    bench->RunPreloaded(repeat);
    EXPECT_EQ(testing::DisarmHeapGuard(), 0) << "repeat " << repeat;
  }
  EXPECT_EQ(bench->processing().count(), 30u * 11u);
}

}  // namespace
}  // namespace fs
