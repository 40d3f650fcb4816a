// The voice channel rendered to WAV files: no sound card is needed, and the file is checked as a
// player would read it (RIFF header, length, loudness), and the words through espeak-ng's own
// phonemes. A missing ALSA PCM is a warning, never a failure. Say() under the heap guard.
#include "fs/drivers/voice.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "support/heap_guard.h"

namespace fs::drivers {
namespace {

constexpr double kMinSeconds = 0.4;  // measured 0.687 s ("camera lost"), 1.730 s (the scene)
constexpr double kMaxSeconds = 3.0;
constexpr double kSilenceRms = 300;  // measured speech RMS ~3000-3500 of 32767

struct Wav {
  bool riff_ok = false;
  int channels = 0;
  int rate_hz = 0;
  int bits = 0;
  uint32_t riff_size = 0;
  uint32_t data_size = 0;
  size_t file_size = 0;
  std::vector<int16_t> samples;
  double seconds() const { return rate_hz > 0 ? double(samples.size()) / rate_hz : 0; }
  double rms() const {
    double sum = 0;
    for (int16_t s : samples) sum += double(s) * s;
    return samples.empty() ? 0 : std::sqrt(sum / samples.size());
  }
};

uint32_t U32(const unsigned char* p) {
  return p[0] | (p[1] << 8) | (p[2] << 16) | (uint32_t(p[3]) << 24);
}
uint16_t U16(const unsigned char* p) { return uint16_t(p[0] | (p[1] << 8)); }

Wav ReadWav(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  Wav w;
  w.file_size = bytes.size();
  if (bytes.size() < 44) return w;
  const unsigned char* b = bytes.data();
  w.riff_ok = std::memcmp(b, "RIFF", 4) == 0 && std::memcmp(b + 8, "WAVEfmt ", 8) == 0 &&
              U32(b + 16) == 16 && U16(b + 20) == 1 && std::memcmp(b + 36, "data", 4) == 0;
  w.riff_size = U32(b + 4);
  w.channels = U16(b + 22);
  w.rate_hz = int(U32(b + 24));
  w.bits = U16(b + 34);
  w.data_size = U32(b + 40);
  const size_t n = std::min<size_t>(w.data_size, bytes.size() - 44) / 2;
  w.samples.resize(n);
  std::memcpy(w.samples.data(), b + 44, n * 2);
  return w;
}

std::filesystem::path TempWav(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("fs_voice_" + name + ".wav");
}

VoiceConfig WavConfig(const std::filesystem::path& path) {
  VoiceConfig c;
  c.enabled = true;
  c.device = path.string();
  return c;
}

// Renders `text` to a WAV and returns it, with espeak-ng's phonemes for the same text.
Wav Render(const std::string& name, const std::string& text, std::string* phonemes) {
  const std::filesystem::path path = TempWav(name);
  auto voice = Voice::Open(WavConfig(path));
  EXPECT_TRUE(voice.ok()) << voice.status().message();
  if (!voice.ok()) return {};
  EXPECT_TRUE((*voice)->warning().empty());
  if (phonemes != nullptr) {
    auto p = (*voice)->Phonemes(text);
    EXPECT_TRUE(p.ok()) << p.status().message();
    if (p.ok()) *phonemes = *p;
  }
  EXPECT_TRUE((*voice)->Say(text));
  (*voice)->Start();
  // Synthesis runs ~10x faster than real time; the counters say when it is done.
  for (int i = 0; i < 500 && (*voice)->counters().said + (*voice)->counters().failed == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (*voice)->Stop();
  EXPECT_EQ((*voice)->counters().said, 1u);
  EXPECT_EQ((*voice)->counters().failed, 0u);
  return ReadWav(path);
}

void ExpectSpeech(const Wav& w) {
  EXPECT_TRUE(w.riff_ok);
  EXPECT_EQ(w.channels, 1);
  EXPECT_EQ(w.bits, 16);
  EXPECT_EQ(w.rate_hz, 22050);  // espeak-ng's rate
  EXPECT_EQ(w.data_size + 44, w.file_size) << "data size in the header";
  EXPECT_EQ(w.riff_size + 8, w.file_size) << "RIFF size in the header";
  EXPECT_GE(w.seconds(), kMinSeconds);
  EXPECT_LE(w.seconds(), kMaxSeconds);
  EXPECT_GT(w.rms(), kSilenceRms);
}

TEST(Voice, CameraLostRendersAsAShortLoudPhraseOfThoseWords) {
  std::string phonemes;
  const Wav w = Render("camera_lost", "camera lost", &phonemes);
  ExpectSpeech(w);
  std::printf("camera lost: %.3f s, rms %.0f, phonemes [%s]\n", w.seconds(), w.rms(),
              phonemes.c_str());
  // espeak-ng 1.51 (en): "k'am@-r@ l'0st".
  EXPECT_NE(phonemes.find("k'am@"), std::string::npos) << phonemes;
  EXPECT_NE(phonemes.find("l'0st"), std::string::npos) << phonemes;
}

TEST(Voice, SceneDescriptionRendersEveryWord) {
  std::string phonemes;
  const Wav w = Render("scene", "target up and left, near", &phonemes);
  ExpectSpeech(w);
  std::printf("scene: %.3f s, rms %.0f, phonemes [%s]\n", w.seconds(), w.rms(), phonemes.c_str());
  // espeak-ng 1.51 (en): "t'A@gI2t ,Vp_:_: and l'Eft n'i@3" (two clauses: the comma).
  for (const char* word : {"t'A@gI2t", "Vp", "l'Eft", "n'i@3"}) {
    EXPECT_NE(phonemes.find(word), std::string::npos) << word << " in " << phonemes;
  }
  EXPECT_GT(w.seconds(), 1.0) << "five words take longer than two";
}

TEST(Voice, SayOnAFullQueueReturnsFalseAndCountsIt) {
  auto voice = Voice::Open(WavConfig(TempWav("full")));
  ASSERT_TRUE(voice.ok()) << voice.status().message();
  // Not started: nothing drains, so the queue fills exactly.
  for (size_t i = 0; i < kVoiceQueueSlots; ++i) EXPECT_TRUE((*voice)->Say("ready"));
  EXPECT_FALSE((*voice)->Say("ready"));
  EXPECT_FALSE((*voice)->Say("paused"));
  EXPECT_EQ((*voice)->counters().dropped_full, 2u);
}

TEST(Voice, SayAllocatesNothing) {
  auto voice = Voice::Open(WavConfig(TempWav("heap")));
  ASSERT_TRUE(voice.ok()) << voice.status().message();
  const std::string long_text(300, 'a');
  // The guard counts every thread: the voice thread is not started, so only Say() runs.
  testing::ArmHeapGuard();
  bool ok = (*voice)->Say("camera lost");
  ok = (*voice)->Say(long_text) && ok;
  for (size_t i = 0; i < kVoiceQueueSlots; ++i) (void)(*voice)->Say("tool found");  // and full
  const int64_t calls = testing::DisarmHeapGuard();
  EXPECT_TRUE(ok);
  EXPECT_EQ(calls, 0);
  EXPECT_EQ((*voice)->counters().truncated, 1u);
  EXPECT_EQ((*voice)->counters().dropped_full, 2u);
}

TEST(Voice, LongTextIsCutAtTheLimitAndStillSpoken) {
  const Wav w = Render("long", std::string(40, 'x') + " " + std::string(200, 'y'), nullptr);
  EXPECT_TRUE(w.riff_ok);
  EXPECT_GT(w.samples.size(), 0u);
}

TEST(Voice, MissingAlsaDeviceIsAWarningAndDropsSpeech) {
  VoiceConfig c;
  c.enabled = true;
  c.device = "fs-no-such-pcm";
  auto voice = Voice::Open(c);
  ASSERT_TRUE(voice.ok()) << voice.status().message();
  const std::string& warning = (*voice)->warning();
  std::printf("warning: %s\n", warning.c_str());
  EXPECT_NE(warning.find("fs-no-such-pcm"), std::string::npos) << warning;
  EXPECT_NE(warning.find("voice.device"), std::string::npos) << warning;
  EXPECT_EQ(warning.find('\n'), std::string::npos) << "one line";
  EXPECT_TRUE((*voice)->Say("camera lost"));
  (*voice)->Start();
  for (int i = 0; i < 200 && (*voice)->counters().dropped_no_device == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  (*voice)->Stop();
  EXPECT_EQ((*voice)->counters().dropped_no_device, 1u);
  EXPECT_EQ((*voice)->counters().said, 0u);
  EXPECT_EQ((*voice)->counters().failed, 0u);
}

TEST(Voice, MissingDataDirIsAnErrorNamingThePackage) {
  VoiceConfig c = WavConfig(TempWav("nodata"));
  c.data_dir = "/nonexistent/fs-espeak";
  auto voice = Voice::Open(c);
  ASSERT_FALSE(voice.ok());
  EXPECT_EQ(voice.status().code(), StatusCode::kNotFound);
  EXPECT_NE(voice.status().message().find("espeak-ng-data"), std::string::npos)
      << voice.status().message();
}

TEST(Voice, UnknownVoiceNameIsAnErrorNamingTheKey) {
  VoiceConfig c = WavConfig(TempWav("novoice"));
  c.voice = "fs-no-such-voice";
  auto voice = Voice::Open(c);
  ASSERT_FALSE(voice.ok());
  EXPECT_EQ(voice.status().code(), StatusCode::kNotFound);
  EXPECT_NE(voice.status().message().find("voice.voice"), std::string::npos);
}

TEST(Voice, OnlyOneVoiceAtATime) {
  auto first = Voice::Open(WavConfig(TempWav("one")));
  ASSERT_TRUE(first.ok()) << first.status().message();
  auto second = Voice::Open(WavConfig(TempWav("two")));
  ASSERT_FALSE(second.ok());
  EXPECT_EQ(second.status().code(), StatusCode::kFailedPrecondition);
}

TEST(Voice, SayAfterStopIsRefusedAndTheFileStaysWhole) {
  const std::filesystem::path path = TempWav("stopped");
  auto voice = Voice::Open(WavConfig(path));
  ASSERT_TRUE(voice.ok()) << voice.status().message();
  (*voice)->Start();
  (*voice)->Stop();
  EXPECT_FALSE((*voice)->Say("ready"));
  (*voice)->Stop();  // twice is fine
  const Wav w = ReadWav(path);
  EXPECT_TRUE(w.riff_ok);
  EXPECT_EQ(w.file_size, 44u);  // a valid, empty WAV
}

// The nice value (field 19 of /proc/<pid>/task/<tid>/stat) of every thread of this process.
std::vector<int> ThreadNiceValues() {
  std::vector<int> nice;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task")) {
    char text[1024] = {};
    std::FILE* f = std::fopen((task.path() / "stat").c_str(), "r");
    if (f == nullptr) continue;  // the thread ended meanwhile
    const size_t got = std::fread(text, 1, sizeof text - 1, f);
    std::fclose(f);
    const std::string stat(text, got);
    // Fields after "(comm) " start at 3 (state), separated by single spaces.
    size_t at = stat.rfind(')') + 2;
    for (int i = 3; i < 19 && at != std::string::npos; ++i) at = stat.find(' ', at) + 1;
    nice.push_back(std::atoi(stat.c_str() + at));
  }
  return nice;
}

TEST(Voice, TheVoiceThreadRunsBelowTheLoop) {
  auto voice = Voice::Open(WavConfig(TempWav("nice")));
  ASSERT_TRUE(voice.ok()) << voice.status().message();
  (*voice)->Start();
  bool found = false;
  for (int i = 0; i < 100 && !found; ++i) {
    for (int n : ThreadNiceValues()) found = found || n == 10;
    if (!found) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  (*voice)->Stop();
  EXPECT_TRUE(found) << "no thread at nice 10";
}

TEST(Voice, DisabledVoiceIsInertAndSaysNothing) {
  auto voice = Voice::Open(VoiceConfig{});
  ASSERT_TRUE(voice.ok());
  EXPECT_FALSE((*voice)->enabled());
  EXPECT_FALSE((*voice)->Say("ready"));
  (*voice)->Start();
  (*voice)->Stop();
  EXPECT_EQ((*voice)->counters().dropped_full, 0u);
}

}  // namespace
}  // namespace fs::drivers
