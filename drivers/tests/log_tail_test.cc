// The tail the libcamera module keeps libcamera's log in (drivers/src/log_tail.h), written to
// through a std::ostream as libcamera does.
#include "log_tail.h"

#include <gtest/gtest.h>

#include <ostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs::drivers {
namespace {

constexpr size_t kSmall = 32;

TEST(LogTail, GivesBackWhatFitsOnceThenNothing) {
  LogTail tail(kSmall);
  std::ostream out(&tail);
  out << "ERROR one\n" << 'x' << "\n";
  EXPECT_EQ(tail.Take(), "ERROR one\nx\n");
  EXPECT_EQ(tail.Take(), "");
}

TEST(LogTail, KeepsTheNewestWholeLinesWhenFull) {
  LogTail tail(kSmall);
  std::ostream out(&tail);
  for (int i = 0; i < 10; ++i) out << "line " << i << "\n";  // 70 bytes
  const std::string kept = tail.Take();
  EXPECT_LE(kept.size(), kSmall);
  // The oldest kept byte of the ring is mid-line; what is given starts at the next line.
  EXPECT_EQ(kept, "line 6\nline 7\nline 8\nline 9\n");
}

TEST(LogTail, OneLineLongerThanTheBufferGivesNothingRatherThanItsEnd) {
  LogTail tail(kSmall);
  std::ostream out(&tail);
  out << std::string(3 * kSmall, 'a');
  EXPECT_EQ(tail.Take(), "");
}

TEST(LogTail, LinesWrittenFromSeveralThreadsArriveWhole) {
  constexpr int kThreads = 4;
  constexpr int kLines = 200;
  LogTail tail(64 * 1024);
  std::ostream out(&tail);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&out, t] {
      const std::string line = "thread " + std::to_string(t) + " says something longer\n";
      for (int i = 0; i < kLines; ++i) out << line;  // one write per line, as libcamera's
    });
  }
  for (std::thread& thread : threads) thread.join();
  std::istringstream kept(tail.Take());
  int lines = 0;
  for (std::string line; std::getline(kept, line); ++lines) {
    ASSERT_EQ(line.rfind("thread ", 0), 0U) << line;
    ASSERT_EQ(line.substr(8), " says something longer") << line;
  }
  EXPECT_EQ(lines, kThreads * kLines);
}

}  // namespace
}  // namespace fs::drivers
