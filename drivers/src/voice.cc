#include "fs/drivers/voice.h"

#include <alsa/asoundlib.h>
#include <espeak-ng/espeak_ng.h>
#include <espeak-ng/speak_lib.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace fs::drivers {
namespace {

// espeak-ng's engine is process-global: one Voice at a time, initialised once (voice.h).
std::atomic<bool> g_engine_in_use{false};
bool g_engine_ready = false;  // only touched by the Voice holding g_engine_in_use
int g_engine_rate_hz = 0;
Voice* g_speaking = nullptr;
constexpr int kVoiceNice = 10;  // the Voice inside espeak_ng_Synthesize (its thread only)

bool EndsWith(std::string_view s, std::string_view end) {
  return s.size() >= end.size() && s.substr(s.size() - end.size()) == end;
}

bool IsFile(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// check_data_path() in espeak-ng takes either <dir>/espeak-ng-data or the data dir itself, and
// silently falls back to its default when neither is there: check first, so a wrong dir is ours.
bool HasData(const std::string& dir) {
  return IsFile(dir + "/espeak-ng-data/phontab") || IsFile(dir + "/phontab");
}

std::string EngineMessage(espeak_ng_STATUS status) {
  char text[256] = {};
  espeak_ng_GetStatusCodeMessage(status, text, sizeof text);
  return text;
}

// ALSA prints its own lines to stderr ("ALSA lib pcm.c:...: Unknown PCM"); ours say it once.
void QuietAlsa(const char*, int, const char*, int, const char*, ...) {}

// The 44-byte canonical RIFF/WAVE header for 16-bit mono PCM.
void WriteWavHeader(std::FILE* f, int rate_hz, uint32_t data_bytes) {
  auto u32 = [&](uint32_t v) {
    const unsigned char b[4] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8),
                                static_cast<unsigned char>(v >> 16),
                                static_cast<unsigned char>(v >> 24)};
    std::fwrite(b, 1, 4, f);
  };
  auto u16 = [&](uint16_t v) {
    const unsigned char b[2] = {static_cast<unsigned char>(v), static_cast<unsigned char>(v >> 8)};
    std::fwrite(b, 1, 2, f);
  };
  std::fwrite("RIFF", 1, 4, f);
  u32(36 + data_bytes);
  std::fwrite("WAVEfmt ", 1, 8, f);
  u32(16);  // fmt chunk size
  u16(1);   // PCM
  u16(1);   // mono
  u32(static_cast<uint32_t>(rate_hz));
  u32(static_cast<uint32_t>(rate_hz) * 2);  // bytes per second
  u16(2);                                   // block align
  u16(16);                                  // bits per sample
  std::fwrite("data", 1, 4, f);
  u32(data_bytes);
}

}  // namespace

struct VoiceCallback {
  // Runs on the voice thread, inside espeak_ng_Synthesize (synchronous mode).
  static int Synth(short* wav, int count, espeak_EVENT* /*events*/) {
    Voice* voice = g_speaking;
    if (voice == nullptr) return 1;
    if (wav == nullptr) return 0;  // the end of the utterance
    return voice->Write(wav, count) ? 0 : 1;
  }
};

Result<std::unique_ptr<Voice>> Voice::Open(const VoiceConfig& config) {
  std::unique_ptr<Voice> voice(new Voice());
  voice->config_ = config;
  if (!config.enabled) return voice;
  if (config.rate_wpm < 80 || config.rate_wpm > 450) {
    return Status::InvalidArgument("voice.rate_wpm: " + std::to_string(config.rate_wpm) +
                                   " is out of range (80..450)");
  }
  if (config.volume < 0 || config.volume > 200) {
    return Status::InvalidArgument("voice.volume: " + std::to_string(config.volume) +
                                   " is out of range (0..200)");
  }
  if (!config.data_dir.empty() && !HasData(config.data_dir)) {
    return Status::NotFound("voice: no espeak-ng data (phontab) in " + config.data_dir +
                            " (install espeak-ng-data, or point the data dir at it)");
  }
  if (g_engine_in_use.exchange(true)) {
    return Status::FailedPrecondition(
        "voice: another Voice is open in this process (espeak-ng has one engine; stop it first)");
  }
  voice->owns_engine_ = true;  // released by the destructor, also on the errors below

  if (!g_engine_ready) {
    espeak_ng_InitializePath(config.data_dir.empty() ? nullptr : config.data_dir.c_str());
    espeak_ng_ERROR_CONTEXT context = nullptr;
    const espeak_ng_STATUS status = espeak_ng_Initialize(&context);
    espeak_ng_ClearErrorContext(&context);
    if (status != ENS_OK) {
      const char* where = nullptr;
      espeak_Info(&where);
      return Status::NotFound("voice: espeak-ng cannot load its data from " +
                              std::string(where != nullptr ? where : "its default path") + ": " +
                              EngineMessage(status) + " (install espeak-ng-data)");
    }
    // Synchronous: samples come back through the callback on the calling (voice) thread, and
    // espeak-ng opens no audio device of its own.
    const espeak_ng_STATUS out = espeak_ng_InitializeOutput(ENOUTPUT_MODE_SYNCHRONOUS, 0, nullptr);
    if (out != ENS_OK) {
      return Status::Internal("voice: espeak-ng output setup failed: " + EngineMessage(out) +
                              " (reinstall libespeak-ng1)");
    }
    espeak_SetSynthCallback(&VoiceCallback::Synth);
    g_engine_rate_hz = espeak_ng_GetSampleRate();
    g_engine_ready = true;
  }
  voice->sample_rate_hz_ = g_engine_rate_hz;
  if (espeak_ng_SetVoiceByName(config.voice.c_str()) != ENS_OK) {
    return Status::NotFound("voice.voice: '" + config.voice +
                            "' is not an espeak-ng voice (e.g. en, en-us, en-gb; `espeak-ng "
                            "--voices` lists them)");
  }
  espeak_ng_SetParameter(espeakRATE, config.rate_wpm, 0);
  espeak_ng_SetParameter(espeakVOLUME, config.volume, 0);

  if (EndsWith(config.device, ".wav")) {
    voice->wav_ = std::fopen(config.device.c_str(), "wb");
    if (voice->wav_ == nullptr) {
      const int error = errno;
      return Status::FromErrno(error, "voice.device: cannot create " + config.device + ": " +
                                          std::strerror(error) +
                                          " (check the directory exists and is writable)");
    }
    WriteWavHeader(voice->wav_, voice->sample_rate_hz_, 0);  // sizes filled in by Stop()
    voice->sink_ = Sink::kWav;
  } else {
    snd_lib_error_set_handler(&QuietAlsa);
    voice->sink_ = Sink::kAlsa;
    std::string error;
    if (!voice->OpenAlsa(&error)) {
      voice->warning_ = "voice: cannot open ALSA PCM '" + config.device + "': " + error +
                        " (speech is dropped; set voice.device to a PCM `aplay -L` lists)";
    }
  }
  voice->enabled_ = true;
  voice->accepting_.store(true, std::memory_order_release);
  return voice;
}

Voice::~Voice() {
  Stop();
  if (owns_engine_) g_engine_in_use.store(false);
}

bool Voice::OpenAlsa(std::string* error) {
  snd_pcm_t* pcm = nullptr;
  // Non-blocking open: a device held by another program fails at once instead of waiting.
  int rc = snd_pcm_open(&pcm, config_.device.c_str(), SND_PCM_STREAM_PLAYBACK, SND_PCM_NONBLOCK);
  if (rc == 0) rc = snd_pcm_nonblock(pcm, 0);
  if (rc == 0) {
    // Resampling allowed (plug), 200 ms of buffer: a short phrase starts at once.
    rc = snd_pcm_set_params(pcm, SND_PCM_FORMAT_S16_LE, SND_PCM_ACCESS_RW_INTERLEAVED, 1,
                            static_cast<unsigned>(sample_rate_hz_), 1, 200'000);
  }
  if (rc < 0) {
    if (error != nullptr) *error = snd_strerror(rc);
    if (pcm != nullptr) snd_pcm_close(pcm);
    return false;
  }
  pcm_ = pcm;
  return true;
}

void Voice::Start() {
  if (!enabled_ || thread_.joinable()) return;
  stop_.store(false, std::memory_order_release);
  thread_ = std::thread([this] { Run(); });
}

void Voice::Stop() {
  accepting_.store(false, std::memory_order_release);  // Say() refuses from now on
  if (thread_.joinable()) {
    stop_.store(true, std::memory_order_release);
    wake_.fetch_add(1, std::memory_order_release);
    wake_.notify_one();
    thread_.join();
  }
  CloseSink();
}

bool Voice::Say(std::string_view text) {
  if (!accepting_.load(std::memory_order_acquire)) return false;
  const size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - head_.load(std::memory_order_acquire) == kVoiceQueueSlots) {
    dropped_full_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  size_t n = text.size();
  if (n > kMaxSayBytes) {
    n = kMaxSayBytes;
    // Back off to a character boundary: never hand espeak-ng half a UTF-8 sequence.
    while (n > 0 && (static_cast<unsigned char>(text[n]) & 0xC0) == 0x80) --n;
    truncated_.fetch_add(1, std::memory_order_relaxed);
  }
  Slot& slot = slots_[tail % kVoiceQueueSlots];
  std::memcpy(slot.text, text.data(), n);
  slot.text[n] = '\0';
  slot.size = static_cast<uint8_t>(n);
  tail_.store(tail + 1, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();  // a futex wake only when the thread waits; nothing allocated
  return true;
}

void Voice::Run() {
  // Below the loop and the tactor thread: a phrase's synthesis is a burst of CPU that must never
  // take a core from a frame. Per-thread nice on Linux; failing to lower it changes nothing.
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), kVoiceNice);
  while (!stop_.load(std::memory_order_acquire)) {
    const uint32_t seen = wake_.load(std::memory_order_acquire);
    const size_t head = head_.load(std::memory_order_relaxed);
    if (head != tail_.load(std::memory_order_acquire)) {
      Speak(slots_[head % kVoiceQueueSlots]);
      head_.store(head + 1, std::memory_order_release);
      continue;
    }
    wake_.wait(seen, std::memory_order_acquire);  // until Say() or Stop() bumps it
  }
}

void Voice::Speak(const Slot& slot) {
  if (slot.size == 0) return;
  if (sink_ == Sink::kAlsa && pcm_ == nullptr && !OpenAlsa(nullptr)) {
    dropped_no_device_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  utterance_failed_ = false;
  g_speaking = this;
  const espeak_ng_STATUS status = espeak_ng_Synthesize(slot.text, slot.size + 1u, 0, POS_CHARACTER,
                                                       0, espeakCHARS_UTF8, nullptr, nullptr);
  g_speaking = nullptr;
  if (stop_.load(std::memory_order_acquire)) return;  // cut short by Stop(): not said, not failed
  if (status != ENS_OK || utterance_failed_) {
    failed_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  FinishUtterance();
  if (!utterance_failed_) said_.fetch_add(1, std::memory_order_relaxed);
}

bool Voice::Write(const int16_t* samples, int count) {
  if (stop_.load(std::memory_order_acquire)) return false;
  if (count <= 0) return true;
  samples_.fetch_add(static_cast<uint64_t>(count), std::memory_order_relaxed);
  if (sink_ == Sink::kWav) {
    const size_t n = std::fwrite(samples, sizeof(int16_t), static_cast<size_t>(count), wav_);
    wav_data_bytes_ += n * sizeof(int16_t);
    if (n != static_cast<size_t>(count)) utterance_failed_ = true;
    return !utterance_failed_;
  }
  // ALSA: blocking writes on this thread; an underrun (-EPIPE) or a suspend is recovered once.
  while (count > 0) {
    snd_pcm_sframes_t done = snd_pcm_writei(pcm_, samples, static_cast<snd_pcm_uframes_t>(count));
    if (done < 0) done = snd_pcm_recover(pcm_, static_cast<int>(done), 1);
    if (done < 0) {
      // The device went away (USB unplugged): closed, reopened for the next utterance.
      snd_pcm_close(pcm_);
      pcm_ = nullptr;
      utterance_failed_ = true;
      return false;
    }
    samples += done;
    count -= static_cast<int>(done);
  }
  return true;
}

void Voice::FinishUtterance() {
  if (sink_ == Sink::kWav) {
    if (std::fflush(wav_) != 0) utterance_failed_ = true;
    return;
  }
  if (pcm_ == nullptr) return;
  // Let the phrase play out, then ready the PCM for the next one.
  if (snd_pcm_drain(pcm_) < 0 || snd_pcm_prepare(pcm_) < 0) {
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
    utterance_failed_ = true;
  }
}

void Voice::CloseSink() {
  if (wav_ != nullptr) {
    // The RIFF and data sizes, now that the length is known.
    if (std::fseek(wav_, 0, SEEK_SET) == 0) {
      WriteWavHeader(wav_, sample_rate_hz_, static_cast<uint32_t>(wav_data_bytes_));
    }
    std::fclose(wav_);
    wav_ = nullptr;
  }
  if (pcm_ != nullptr) {
    snd_pcm_close(pcm_);
    pcm_ = nullptr;
  }
}

Result<std::string> Voice::Phonemes(std::string_view text) {
  if (!enabled_ || thread_.joinable()) {
    return Status::FailedPrecondition(
        "voice: Phonemes() needs an enabled Voice whose thread is not running");
  }
  const std::string copy(text);
  const void* cursor = copy.c_str();
  std::string out;
  while (cursor != nullptr) {
    const char* clause = espeak_TextToPhonemes(&cursor, espeakCHARS_UTF8, 0);
    if (clause == nullptr) break;
    if (!out.empty()) out += ' ';
    out += clause;
  }
  return out;
}

VoiceCounters Voice::counters() const {
  VoiceCounters c;
  c.said = said_.load(std::memory_order_relaxed);
  c.dropped_full = dropped_full_.load(std::memory_order_relaxed);
  c.dropped_no_device = dropped_no_device_.load(std::memory_order_relaxed);
  c.failed = failed_.load(std::memory_order_relaxed);
  c.truncated = truncated_.load(std::memory_order_relaxed);
  c.samples = samples_.load(std::memory_order_relaxed);
  return c;
}

}  // namespace fs::drivers
