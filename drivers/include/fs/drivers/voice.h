// The optional voice channel (`[voice]`, off by default): short spoken states ("camera lost")
// and, on request, what the ring sees ("target up and left, near"), for a wearer who hears
// better than they feel, or for a helper beside them. The tactors stay the ring's language; the
// voice only repeats it in words.
//
//   any ONE producer thread         voice thread (ours)
//   Say(text) ──copy──▶ SPSC slots ──▶ espeak-ng (synchronous, callback) ──▶ ALSA PCM or a WAV
//   never blocks, no heap            may allocate, may block on the device
//
// Why espeak-ng's library (libespeak-ng, Debian's libespeak-ng-dev): it is small (a few MB with
// its data, no model files), runs well on a Pi's CPU, speaks many languages, ships in Debian 12
// and 13 for amd64 and arm64, and can hand samples back through a callback (synchronous mode), so
// one thread of ours owns the timing. Piper or other neural voices need model files and far more
// CPU; festival and flite are larger or English-only and less maintained. Why ALSA here rather
// than espeak-ng's own playback (pcaudiolib): its playback runs on threads of espeak-ng's own and
// picks the device itself, while here the device is a config key, a missing device is one
// warning line of ours, and the same samples can go to a WAV file for tests and the bench.
//
// espeak-ng is one engine per process with global state: one Voice may be open at a time (a
// second Open fails with kFailedPrecondition), and the engine is initialised once and kept for
// the life of the process (espeak_Terminate in 1.51 hung joining its event thread when tried
// here; cf. espeak-ng issue #572), so only the first Open's data_dir counts.
//
// Stop() waits for the phrase being played to drain (a few seconds at most): call it at
// shutdown, not from the loop.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "fs/base/status.h"

struct _snd_pcm;  // ALSA's snd_pcm_t, so this header needs no <alsa/asoundlib.h>

namespace fs::drivers {

// The `[voice]` table.
struct VoiceConfig {
  bool enabled = false;
  // An ALSA PCM name ("default", "plughw:1,0"), or a path ending in ".wav": render to that file
  // instead (tests, the bench). The file is written whole by Stop().
  std::string device = "default";
  std::string voice = "en";  // an espeak-ng voice name
  int rate_wpm = 175;        // 80..450
  int volume = 100;          // 0..200 (espeak-ng's amplitude; 100 is its default)
  // The directory holding espeak-ng-data (or that data itself); empty: espeak-ng's own search
  // (ESPEAK_DATA_PATH, then the package's). Not a key: for tests and unusual installs.
  std::string data_dir;
};

inline constexpr size_t kMaxSayBytes = 120;  // longer text is cut (at a UTF-8 boundary)
inline constexpr size_t kVoiceQueueSlots = 8;

// Snapshot of the counters (any thread; exact after Stop()).
struct VoiceCounters {
  uint64_t said = 0;               // utterances synthesized and handed to the device or file whole
  uint64_t dropped_full = 0;       // Say() refused: every queue slot taken
  uint64_t dropped_no_device = 0;  // no audio device could be opened for an utterance
  uint64_t failed = 0;             // synthesis or a device write failed mid-utterance
  uint64_t truncated = 0;          // Say() text longer than kMaxSayBytes, cut
  uint64_t samples = 0;            // 16-bit mono samples produced, at sample_rate_hz()
};

class Voice {
 public:
  // Start-up. With enabled = false, an inert Voice: no engine, no thread, Say() returns false.
  // Errors: kNotFound when espeak-ng's data is missing ("... (install espeak-ng-data)") or the
  // voice name is unknown (names voice.voice); kInvalidArgument for rate_wpm / volume out of
  // range; kPermissionDenied / kNotFound when a .wav device cannot be created; kFailedPrecondition
  // when another Voice is open. A missing or unusable ALSA device is NOT an error: Open succeeds,
  // warning() says so in one line, and speech is dropped (dropped_no_device) until the device
  // opens (tried again for each utterance).
  static Result<std::unique_ptr<Voice>> Open(const VoiceConfig& config);
  ~Voice();
  Voice(const Voice&) = delete;
  Voice& operator=(const Voice&) = delete;

  // Starts the voice thread (no-op when inert or started). Say() may be called before it: text
  // waits in the queue.
  void Start();
  // Cuts any utterance short, joins the thread, drains nothing more, and writes the WAV's header
  // (RIFF sizes) and closes the device. Safe to call twice; the destructor calls it.
  void Stop();

  // ONE producer thread (the loop's). Copies `text` (cut at kMaxSayBytes) into a queue slot and
  // wakes the voice thread: no allocation, no lock, never blocks. False when inert, stopped, or
  // the queue is full (counted in dropped_full).
  bool Say(std::string_view text);

  // espeak-ng's own phonemes for `text` in its ASCII notation ("k'am@-r@ l'0st"), clauses
  // joined by a space: what the engine will say. Only before Start() or after Stop() (the
  // engine is not thread-safe). Errors: kFailedPrecondition when inert or running.
  Result<std::string> Phonemes(std::string_view text);

  bool enabled() const { return enabled_; }
  // One line when Open found no usable audio device ("voice: cannot open ALSA PCM 'x': ...
  // (speech is dropped; set voice.device ...)"); empty otherwise. Set by Open only.
  const std::string& warning() const { return warning_; }
  int sample_rate_hz() const { return sample_rate_hz_; }
  VoiceCounters counters() const;

 private:
  struct Slot {
    uint8_t size = 0;
    char text[kMaxSayBytes + 1] = {};
  };
  enum class Sink : uint8_t { kNone, kAlsa, kWav };

  Voice() = default;
  void Run();
  void Speak(const Slot& slot);
  bool OpenAlsa(std::string* error);
  // The synth callback's work: samples to the sink; false to abort the utterance.
  bool Write(const int16_t* samples, int count);
  void FinishUtterance();
  void CloseSink();
  friend struct VoiceCallback;  // espeak-ng's synth callback (voice.cc) calls Write()

  VoiceConfig config_;
  bool enabled_ = false;
  bool owns_engine_ = false;
  Sink sink_ = Sink::kNone;
  std::string warning_;
  int sample_rate_hz_ = 0;

  // The queue: a fixed SPSC ring of text slots (drivers may not use firmware's SpscQueue).
  std::array<Slot, kVoiceQueueSlots> slots_{};
  alignas(64) std::atomic<size_t> head_{0};  // consumer
  alignas(64) std::atomic<size_t> tail_{0};  // producer
  std::atomic<uint32_t> wake_{0};            // bumped on every Say and on Stop (atomic wait)
  std::atomic<bool> stop_{false};
  std::atomic<bool> accepting_{false};  // Open() succeeded and Stop() not called
  std::thread thread_;

  // The voice thread's own (ALSA handle, WAV file).
  ::_snd_pcm* pcm_ = nullptr;
  std::FILE* wav_ = nullptr;
  uint64_t wav_data_bytes_ = 0;
  bool utterance_failed_ = false;

  std::atomic<uint64_t> said_{0}, dropped_full_{0}, dropped_no_device_{0}, failed_{0},
      truncated_{0}, samples_{0};
};

}  // namespace fs::drivers
