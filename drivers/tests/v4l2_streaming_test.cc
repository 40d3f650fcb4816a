// V4l2Source, buffers and streaming: how many buffers are asked for and mapped (once), which
// buffer Read() lends and when the others go back to the driver, corrupt buffers, and a frame
// path that allocates nothing. The fake V4L2 kernel is tests/support/fake_v4l2_kernel.h; the
// heap guard (tests/support/heap_guard.h) counts allocations.
#include <gtest/gtest.h>
#include <linux/videodev2.h>

#include <cstdint>

#include "support/heap_guard.h"
#include "v4l2_source_fixture.h"

namespace fs::v4l2_test {
namespace {

TEST_F(V4l2Source, AsksForAtLeastTwoBuffersAndMapsAllTheDriverGives) {
  CameraOptions options = Options();
  options.buffers = 1;
  ASSERT_TRUE(Open(options));
  EXPECT_EQ(cam_.requested_buffers, 2u);
  EXPECT_EQ(source_->buffer_count(), 2);
  EXPECT_EQ(cam_.mmaps, 2);
  EXPECT_EQ(CountInState(cam_, fake::BufferState::kQueued), 2);
  EXPECT_TRUE(cam_.streaming);
}

TEST_F(V4l2Source, WithThreeBuffersReadyReadReturnsTheNewestAndRequeuesTheOthers) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int first = Capture();
  const int second = Capture();
  const int newest = Capture();
  ASSERT_GE(first, 0);
  ASSERT_GE(second, 0);
  ASSERT_GE(newest, 0);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);

  EXPECT_EQ(f.sequence, 2u);
  EXPECT_EQ(f.timestamp_us, fake::TimestampUs(2));
  EXPECT_EQ(BufferHolding(cam_, f.y), newest);
  EXPECT_EQ(f.y[0], LumaAt(0, 0, 2));
  EXPECT_EQ(source_->dropped(), 2u);
  EXPECT_EQ(source_->frames(), 1u);
  using fake::BufferState;
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(first)].state, BufferState::kQueued);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(second)].state, BufferState::kQueued);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(newest)].state, BufferState::kDequeued)
      << "the lent buffer stays out of the queue until the next Read";
  EXPECT_EQ(CountInState(cam_, BufferState::kQueued), kBuffers - 1);
}

TEST_F(V4l2Source, TheLentBufferIsRequeuedAtTheNextRead) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int lent = Capture();
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  ASSERT_EQ(cam_.buffers[static_cast<size_t>(lent)].state, fake::BufferState::kDequeued);
  EXPECT_EQ(source_->Read(f), ReadResult::kTimeout);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(lent)].state, fake::BufferState::kQueued);
  EXPECT_EQ(CountInState(cam_, fake::BufferState::kQueued), kBuffers);
}

TEST_F(V4l2Source, CorruptBuffersAreRequeuedAndNotLent) {
  OpenWith({V4L2_PIX_FMT_NV12});
  const int good = Capture();
  const int corrupt = Capture(V4L2_BUF_FLAG_ERROR);
  Frame f;
  ASSERT_EQ(source_->Read(f), ReadResult::kFrame);
  EXPECT_EQ(BufferHolding(cam_, f.y), good);
  EXPECT_EQ(f.sequence, 0u);
  EXPECT_EQ(source_->corrupt(), 1u);
  EXPECT_EQ(source_->dropped(), 0u);
  EXPECT_EQ(cam_.buffers[static_cast<size_t>(corrupt)].state, fake::BufferState::kQueued);
}

TEST_F(V4l2Source, MapsEveryBufferOnceAtOpenAndNeverDuringAThousandReads) {
  OpenWith({V4L2_PIX_FMT_NV12});
  EXPECT_EQ(cam_.mmaps, kBuffers);
  constexpr int kReads = 1000;
  Frame f;
  for (int i = 0; i < kReads; ++i) {
    Capture();
    if (i % 3 == 0) Capture();  // sometimes two ready: one is dropped
    ASSERT_EQ(source_->Read(f), ReadResult::kFrame) << i;
    ASSERT_GE(BufferHolding(cam_, f.y), 0);
  }
  EXPECT_EQ(cam_.mmaps, kBuffers);
  EXPECT_EQ(cam_.munmaps, 0);
  EXPECT_EQ(source_->frames(), static_cast<uint64_t>(kReads));
  EXPECT_EQ(source_->dropped(), static_cast<uint64_t>((kReads + 2) / 3));
  EXPECT_EQ(cam_.opens, 1);

  source_.reset();
  EXPECT_EQ(cam_.munmaps, kBuffers);
  EXPECT_EQ(cam_.open_fds(), 0);
  EXPECT_EQ(cam_.streamoffs, 1) << "STREAMOFF before closing";
}

TEST_F(V4l2Source, ReadAllocatesNothingForAnyFormat) {
  for (const uint32_t format :
       {V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_YUV420, V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_GREY}) {
    source_.reset();
    OpenWith({format});
    constexpr int kReads = 200;
    int64_t allocations = 0;
    int frames = 0;
    Frame f;
    for (int i = 0; i < kReads; ++i) {
      Capture();
      if (i % 2 == 0) Capture();
      testing::ArmHeapGuard();
      frames += source_->Read(f) == ReadResult::kFrame;
      allocations += testing::DisarmHeapGuard();
    }
    testing::ArmHeapGuard();
    const ReadResult timeout = source_->Read(f);  // nothing ready
    allocations += testing::DisarmHeapGuard();
    EXPECT_EQ(timeout, ReadResult::kTimeout);
    EXPECT_EQ(frames, kReads);
    EXPECT_EQ(allocations, 0) << "format " << format;
  }
}

}  // namespace
}  // namespace fs::v4l2_test
