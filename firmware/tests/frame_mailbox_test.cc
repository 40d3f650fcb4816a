// The loop-to-page triple buffer: the newest publication wins, the plane is downscaled, and a
// reader on another thread never sees a slot half written.
#include "fs/firmware/frame_mailbox.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

namespace fs::firmware {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;

TEST(FrameMailbox, HasNothingToReadUntilTheFirstPublication) {
  FrameMailbox box(kWidth, kHeight);
  LoopSnapshot s;
  std::vector<uint8_t> luma(box.image_bytes());
  EXPECT_FALSE(box.ReadNewest(s, luma));
  EXPECT_EQ(s.sequence, 0u);
}

TEST(FrameMailbox, KeepsEveryOtherPixelOfEveryOtherRowOfAVgaFrame) {
  FrameMailbox box(kWidth, kHeight);
  ASSERT_EQ(box.width(), 320);
  ASSERT_EQ(box.height(), 240);
  ASSERT_EQ(box.scale(), 2);
  constexpr int kStride = kWidth + 32;  // padded rows, as cameras hand them over
  std::vector<uint8_t> y(static_cast<size_t>(kStride) * kHeight, 0);
  for (int r = 0; r < kHeight; ++r) {
    for (int c = 0; c < kWidth; ++c)
      y[static_cast<size_t>(r) * kStride + c] = static_cast<uint8_t>(r + c);
  }
  LoopSnapshot in;
  in.paused = true;
  in.counters.frames = 7;
  box.Publish(in, y.data(), kStride);
  LoopSnapshot out;
  std::vector<uint8_t> luma(box.image_bytes());
  ASSERT_TRUE(box.ReadNewest(out, luma));
  EXPECT_EQ(out.sequence, 1u);
  EXPECT_TRUE(out.paused);
  EXPECT_EQ(out.counters.frames, 7u);
  EXPECT_EQ(out.width, 320);
  EXPECT_EQ(out.height, 240);
  EXPECT_EQ(luma[0], 0);
  EXPECT_EQ(luma[1], 2);                                       // source column 2
  EXPECT_EQ(luma[320 * 3 + 5], static_cast<uint8_t>(6 + 10));  // source row 6, column 10
}

// NV12 (the Pi camera's): U and V interleaved in one plane, chroma_step 2. The view's chroma
// sample (i, j) is the camera's (2i, 2j) at scale 2, so it lines up with the view's luma.
TEST(FrameMailbox, KeepsTheChromaAlignedWithTheLumaForNv12) {
  FrameMailbox m(640, 480);
  ASSERT_EQ(m.chroma_width(), 160);
  ASSERT_EQ(m.chroma_height(), 120);
  std::vector<uint8_t> y(640 * 480, 0), uv(640 * 240);
  for (int r = 0; r < 240; ++r) {
    for (int c = 0; c < 320; ++c) {
      uv[static_cast<size_t>(r) * 640 + 2 * c] = static_cast<uint8_t>(c);      // U: its column
      uv[static_cast<size_t>(r) * 640 + 2 * c + 1] = static_cast<uint8_t>(r);  // V: its row
    }
  }
  const vision::YuvView frame{{y.data(), 640, 480, 640}, uv.data(), uv.data() + 1, 640, 2};
  m.Publish(LoopSnapshot{}, frame);
  LoopSnapshot s;
  std::vector<uint8_t> luma(m.image_bytes()), u(m.chroma_bytes()), v(m.chroma_bytes());
  ASSERT_TRUE(m.ReadNewest(s, luma, u, v));
  for (int j : {0, 1, 59, 119}) {
    for (int i : {0, 1, 80, 159}) {
      EXPECT_EQ(u[static_cast<size_t>(j) * 160 + i], static_cast<uint8_t>(2 * i)) << i << "," << j;
      EXPECT_EQ(v[static_cast<size_t>(j) * 160 + i], static_cast<uint8_t>(2 * j)) << i << "," << j;
    }
  }
}

TEST(FrameMailbox, TheReaderGetsTheNewestOfManyPublications) {
  FrameMailbox box(320, 240);
  std::vector<uint8_t> y(320 * 240);
  LoopSnapshot in;
  for (int i = 1; i <= 5; ++i) {
    std::fill(y.begin(), y.end(), static_cast<uint8_t>(i));
    in.record.frame = i;
    box.Publish(in, y.data(), 320);
  }
  LoopSnapshot out;
  std::vector<uint8_t> luma(box.image_bytes());
  ASSERT_TRUE(box.ReadNewest(out, luma));
  EXPECT_EQ(out.record.frame, 5);
  EXPECT_EQ(out.sequence, 5u);
  EXPECT_EQ(luma[100], 5);
  // Nothing new: the same publication again, not an older one.
  ASSERT_TRUE(box.ReadNewest(out, luma));
  EXPECT_EQ(out.sequence, 5u);
}

TEST(FrameMailbox, PublishStateKeepsTheLastImage) {
  FrameMailbox box(320, 240);
  std::vector<uint8_t> y(320 * 240, 77);
  LoopSnapshot in;
  box.Publish(in, y.data(), 320);
  in.state = LoopState::kStalled;
  box.PublishState(in);
  LoopSnapshot out;
  std::vector<uint8_t> luma(box.image_bytes());
  ASSERT_TRUE(box.ReadNewest(out, luma));
  EXPECT_EQ(out.state, LoopState::kStalled);
  EXPECT_EQ(out.sequence, 2u);
  EXPECT_EQ(luma[0], 77);
  EXPECT_EQ(luma[luma.size() - 1], 77);
}

// The writer fills each frame with one value and records it; the reader checks that every byte
// it copied out is the value its snapshot names, and that sequences never go back.
TEST(FrameMailbox, AReaderOnAnotherThreadNeverSeesATornSlot) {
  constexpr int kPublications = 20000;
  FrameMailbox box(320, 240);
  std::atomic<bool> done{false};
  std::thread writer([&] {
    std::vector<uint8_t> y(320 * 240);
    LoopSnapshot in;
    for (int i = 1; i <= kPublications; ++i) {
      std::fill(y.begin(), y.end(), static_cast<uint8_t>(i));
      in.record.frame = i;
      in.counters.frames = static_cast<uint64_t>(i);
      box.Publish(in, y.data(), 320);
    }
    done.store(true);
  });
  std::vector<uint8_t> luma(box.image_bytes());
  uint64_t last = 0, reads = 0, torn = 0, backwards = 0;
  while (!done.load() || reads == 0) {
    LoopSnapshot out;
    if (!box.ReadNewest(out, luma)) continue;
    ++reads;
    const uint8_t want = static_cast<uint8_t>(out.record.frame);
    for (uint8_t v : luma) torn += v != want;
    torn += out.counters.frames != static_cast<uint64_t>(out.record.frame);
    backwards += out.sequence < last;
    last = out.sequence;
  }
  writer.join();
  EXPECT_EQ(torn, 0u) << "bytes from another publication in " << reads << " reads";
  EXPECT_EQ(backwards, 0u);
  LoopSnapshot out;
  ASSERT_TRUE(box.ReadNewest(out, luma));
  EXPECT_EQ(out.record.frame, kPublications);
}

}  // namespace
}  // namespace fs::firmware
