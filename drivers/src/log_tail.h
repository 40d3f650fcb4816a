// The last lines written to a std::ostream, in a buffer of fixed size: where the libcamera module
// sends libcamera's own log, so that lines harmless on a working camera (trixie's libcamera 0.4
// on a machine without /dev/dma_heap: "Could not open any dma-buf provider") stay off the
// terminal and the journal, and are printed only when opening the camera fails, where they may
// say why. Kept apart from libcamera_source.cc so the host tests can check it without libcamera;
// shipped beside it in the module kit.
#pragma once

#include <cstddef>
#include <mutex>
#include <streambuf>
#include <string>
#include <vector>

namespace fs::drivers {

// libcamera writes from its own threads as well as the caller's, so every write takes a lock.
// The buffer is allocated once; a write allocates nothing.
class LogTail final : public std::streambuf {
 public:
  explicit LogTail(size_t capacity) : ring_(capacity) {}

  // Returns what is kept, oldest first, and empties the buffer. When older text was overwritten,
  // it starts at the first whole line (nothing if no line ends in what is kept).
  std::string Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string text;
    text.reserve(size_);
    for (size_t i = 0; i < size_; ++i) text += ring_[(start_ + i) % ring_.size()];
    if (overwritten_) {
      const size_t end = text.find('\n');
      text.erase(0, end == std::string::npos ? text.size() : end + 1);
    }
    start_ = size_ = 0;
    overwritten_ = false;
    return text;
  }

 protected:
  int_type overflow(int_type c) override {
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char ch = traits_type::to_char_type(c);
    std::lock_guard<std::mutex> lock(mutex_);
    Put(&ch, 1);
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Put(s, static_cast<size_t>(n));
    return n;
  }

 private:
  void Put(const char* s, size_t n) {
    if (ring_.empty()) return;
    for (size_t i = 0; i < n; ++i) {
      ring_[(start_ + size_) % ring_.size()] = s[i];
      if (size_ < ring_.size()) {
        ++size_;
      } else {
        start_ = (start_ + 1) % ring_.size();
        overwritten_ = true;
      }
    }
  }

  std::mutex mutex_;
  std::vector<char> ring_;
  size_t start_ = 0;
  size_t size_ = 0;
  bool overwritten_ = false;
};

}  // namespace fs::drivers
