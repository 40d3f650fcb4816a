#include "fs/firmware/frame_mailbox.h"

#include <algorithm>
#include <cstring>

namespace fs::firmware {

FrameMailbox::FrameMailbox(int source_width, int source_height) {
  // The smallest whole factor that fits both limits.
  const int w = std::max(source_width, 1);
  const int h = std::max(source_height, 1);
  scale_ = std::max((w + kMaxWidth - 1) / kMaxWidth, (h + kMaxHeight - 1) / kMaxHeight);
  scale_ = std::max(scale_, 1);
  width_ = w / scale_;
  height_ = h / scale_;
  for (Slot& s : slots_) {
    s.luma = std::make_unique<uint8_t[]>(image_bytes());
    s.u = std::make_unique<uint8_t[]>(chroma_bytes());
    s.v = std::make_unique<uint8_t[]>(chroma_bytes());
    s.snapshot.source_width = source_width;
    s.snapshot.source_height = source_height;
  }
}

void FrameMailbox::Swap() {
  // Release: the slot's contents before it becomes the middle. Acquire: the reader's reads of
  // the slot it gave back (now our back) happened before we write it.
  last_ = back_;
  back_ = middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel) &
          kIndexMask;
}

void FrameMailbox::Finish(Slot& slot, const LoopSnapshot& snapshot) {
  slot.snapshot = snapshot;
  slot.snapshot.sequence = ++sequence_;
  slot.snapshot.width = width_;
  slot.snapshot.height = height_;
  slot.snapshot.scale = scale_;
  Swap();
}

void FrameMailbox::Publish(const LoopSnapshot& snapshot, const vision::YuvView& frame) {
  Slot& slot = slots_[back_];
  uint8_t* out = slot.luma.get();
  for (int r = 0; r < height_; ++r) {
    const uint8_t* row = frame.y.Row(r * scale_);
    if (scale_ == 1) {
      std::memcpy(out, row, static_cast<size_t>(width_));
    } else {
      for (int c = 0; c < width_; ++c) out[c] = row[c * scale_];
    }
    out += width_;
  }
  // Chroma sample (i, j) of the view is the source's (i * scale, j * scale): the view's luma
  // pixel (2i, 2j) is the source's (2i * scale, 2j * scale), so the planes stay aligned.
  const int cw = chroma_width(), ch = chroma_height();
  const int step = std::max(frame.chroma_step, 1) * scale_;
  uint8_t* u = slot.u.get();
  uint8_t* v = slot.v.get();
  for (int r = 0; r < ch; ++r) {
    const ptrdiff_t at = static_cast<ptrdiff_t>(r) * scale_ * frame.chroma_stride;
    const uint8_t* urow = frame.u + at;
    const uint8_t* vrow = frame.v + at;
    for (int c = 0; c < cw; ++c) {
      u[c] = urow[c * step];
      v[c] = vrow[c * step];
    }
    u += cw;
    v += cw;
  }
  Finish(slot, snapshot);
}

void FrameMailbox::Publish(const LoopSnapshot& snapshot, const uint8_t* y, int y_stride) {
  Slot& slot = slots_[back_];
  uint8_t* out = slot.luma.get();
  for (int r = 0; r < height_; ++r) {
    const uint8_t* row = y + static_cast<ptrdiff_t>(r) * scale_ * y_stride;
    for (int c = 0; c < width_; ++c) out[c] = row[c * scale_];
    out += width_;
  }
  std::memset(slot.u.get(), 128, chroma_bytes());
  std::memset(slot.v.get(), 128, chroma_bytes());
  Finish(slot, snapshot);
}

void FrameMailbox::PublishState(const LoopSnapshot& snapshot) {
  Slot& slot = slots_[back_];
  if (last_ != 0xff) {
    // Our last slot is the middle or the reader's front: nobody writes it now, reading is safe.
    std::memcpy(slot.luma.get(), slots_[last_].luma.get(), image_bytes());
    std::memcpy(slot.u.get(), slots_[last_].u.get(), chroma_bytes());
    std::memcpy(slot.v.get(), slots_[last_].v.get(), chroma_bytes());
  } else {
    std::memset(slot.luma.get(), 0, image_bytes());
    std::memset(slot.u.get(), 128, chroma_bytes());
    std::memset(slot.v.get(), 128, chroma_bytes());
  }
  Finish(slot, snapshot);
}

bool FrameMailbox::ReadNewest(LoopSnapshot& snapshot, std::span<uint8_t> luma, std::span<uint8_t> u,
                              std::span<uint8_t> v) {
  if (middle_.load(std::memory_order_relaxed) & kFresh) {
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndexMask;
  }
  const Slot& slot = slots_[front_];
  if (slot.snapshot.sequence == 0) return false;
  snapshot = slot.snapshot;
  if (luma.size() >= image_bytes()) std::memcpy(luma.data(), slot.luma.get(), image_bytes());
  if (u.size() >= chroma_bytes()) std::memcpy(u.data(), slot.u.get(), chroma_bytes());
  if (v.size() >= chroma_bytes()) std::memcpy(v.data(), slot.v.get(), chroma_bytes());
  return true;
}

}  // namespace fs::firmware
