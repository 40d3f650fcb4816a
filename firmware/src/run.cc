#include "fs/firmware/run.h"

#include <cmath>
#include <memory>
#include <vector>

#include "fs/drivers/gpiod_tactors.h"
#include "fs/drivers/libcamera_loader.h"
#include "fs/drivers/v4l2_source.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/button_thread.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/loop.h"
#include "fs/firmware/output_files.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/preemption.h"
#include "fs/firmware/safety.h"
#include "fs/firmware/service.h"
#include "fs/firmware/speech.h"
#include "fs/firmware/summary.h"
#include "fs/firmware/tactor_thread.h"
#include "fs/firmware/web.h"
#include "fs/vision/image.h"

namespace fs::firmware {

namespace {

// Live cameras: a stall is two frame periods without a frame, unless the config says otherwise.
int StallMs(const Config& config) {
  if (config.camera.stall_ms > 0) return config.camera.stall_ms;
  return std::max(20, static_cast<int>(std::ceil(2000.0 / config.camera.fps)));
}

// The run's summary (summary.h): the shared sections, then the service's state at exit.
Status WriteRunSummary(const std::string& path, const Config& config,
                       const drivers::SourceInfo& info, const Loop& loop,
                       std::span<const FrameRecord> records,
                       const drivers::RecordingTactors* recorder,
                       std::span<const PatternStart> starts, const ButtonThread* button) {
  Json j = SummaryHead("run", info, config, loop.counters().frames);
  if (!records.empty()) j["perception"] = PerceptionJson(records);
  CounterRegistry counters;
  loop.RegisterCounters(counters);
  if (button != nullptr) (void)counters.AddAll(button->counters(), kButtonCounterFields);
  j["counters"] = CountersJson(counters);
  j["timing_ms"] = {{"wait", DurationsMsJson(loop.wait_ns())},
                    {"process", DurationsMsJson(loop.process_ns())},
                    {"interval", DurationsMsJson(loop.interval_ns())}};
  if (recorder != nullptr) {
    j["pulses"] = PulsesJson(
        MeasurePulses(recorder->edges(), starts, loop.stopped_us()));
    j["tactors"] = RecordingJson(*recorder);
  }
  j["state"] = LoopStateName(loop.state());
  j["tactor_rt_priority"] = loop.realtime_priority();
  j["stop_signal"] = StopSignal();
  return WriteText(path, j.dump(2) + "\n");
}

// The one line the service log gets when the loop stops: what it did, and that the lines are off.
void LogStopped(std::FILE* log, const Loop& loop) {
  const LoopCounters& c = loop.counters();
  std::fprintf(
      log,
      "fingersight: stopped%s after %llu frames: %llu cues, %llu dropped, %llu late, "
      "%llu overruns, %llu stalls, %llu restarts; processing median %.3g ms, p99 "
      "%.3g ms; all tactors off\n",
      StopSignal() != 0 ? " by signal" : "", static_cast<unsigned long long>(c.frames),
      static_cast<unsigned long long>(c.cues), static_cast<unsigned long long>(c.dropped),
      static_cast<unsigned long long>(c.late_frames), static_cast<unsigned long long>(c.overruns),
      static_cast<unsigned long long>(c.stalls), static_cast<unsigned long long>(c.restarts),
      static_cast<double>(loop.process_ns().Estimate(0.5)) / 1e6,
      static_cast<double>(loop.process_ns().Estimate(0.99)) / 1e6);
}

// A camera that failed to open but may yet come: not plugged in, not enumerated yet, held by
// another program. Anything else (a size the camera cannot take, a module built for another
// libcamera) is the deployer's to fix, and `run` exits with it.
bool WorthWaitingFor(const Status& s) {
  return s.code() == StatusCode::kNotFound || s.code() == StatusCode::kUnavailable ||
         s.code() == StatusCode::kPermissionDenied;
}

// Camera retries back off from 250 ms, doubling to 5 s: a camera plugged in is running within
// about 5 s, and a board without one does not spin.
constexpr int64_t kFirstRetryUs = 250'000;
constexpr int64_t kMaxRetryUs = 5'000'000;

// No camera at start: the ring keeps looking (issue: a service that never gives up). The wearer
// feels camera_lost at once and every state.lost_repeat_ms; the service manager gets READY (the
// service runs and does its job, looking for the camera), a STATUS saying why it waits, and its
// watchdog petted from this loop; the log gets one line, not one per try. Returns the camera, or
// nullptr when a stop signal or --for ended the wait. `starts` logs the patterns played.
Result<std::unique_ptr<drivers::FrameSource>> WaitForCamera(
    const Config& config, Status first, drivers::TactorOutput& tactors, int64_t origin_us,
    int64_t run_for_us, const std::atomic<bool>& stop, ServiceObserver& observer,
    drivers::Voice* voice, std::FILE* log, std::span<PatternStart> starts, size_t& starts_used) {
  Scheduler scheduler(tactors, int64_t{config.tactors.max_on_ms} * 1000);
  scheduler.set_start_log(starts);
  TactorThread thread(scheduler, origin_us, /*poll_us=*/1000,
                      TactorGuards{&stop, nullptr, 0, config.tactors.rt_priority});
  thread.Start();
  RingState ring(Resolved(config.state, config.guidance.pulse_ms, config.tactors.max_on_ms),
                 config.guidance.mode, config.guidance.lost_ms);
  if (log != nullptr) {
    std::fprintf(log,
                 "fingersight: waiting for the camera: %s (trying again every %.0f s at most; "
                 "the wearer feels camera_lost every %.0f s)\n",
                 first.message().c_str(), static_cast<double>(kMaxRetryUs) / 1e6,
                 config.state.lost_repeat_ms / 1000.0);
    std::fflush(log);
  }
  observer.Waiting(first.message());
  int64_t backoff = kFirstRetryUs;
  int64_t next_try = backoff;
  std::unique_ptr<drivers::FrameSource> source;
  while (!stop.load(std::memory_order_relaxed)) {
    const int64_t now = MonotonicUs() - origin_us;
    if (run_for_us > 0 && now >= run_for_us) break;
    // Since "forever": the camera was never there, so camera_lost plays at once.
    // (Kept in a local: a span into a temporary would dangle in the range-for.)
    const Outgoing out = ring.OnNoFrame(now, now - int64_t{config.state.lost_after_ms} * 1000);
    for (const Pattern& p : out.list()) {
      if (!scheduler.Submit(p, now)) continue;
      observer.StatePlayed(static_cast<Cue>(p.cue), now);
      if (voice != nullptr) (void)voice->Say(StatePhrase(static_cast<Cue>(p.cue)));
    }
    observer.Idle(now);
    if (now >= next_try) {
      Result<std::unique_ptr<drivers::FrameSource>> opened = OpenCameraSource(config);
      if (opened.ok()) {
        source = std::move(opened.value());
        break;
      }
      if (!WorthWaitingFor(opened.status())) {
        thread.Stop();
        starts_used = scheduler.starts().size();
        return opened.status();
      }
      backoff = std::min(backoff * 2, kMaxRetryUs);
      next_try = now + backoff;
    }
    SleepUntilUs(origin_us + std::min(next_try, now + 100'000));
  }
  thread.Stop();  // joins, then every line off: the loop's tactor thread takes over
  starts_used = scheduler.starts().size();
  if (source != nullptr && log != nullptr) {
    std::fprintf(log, "fingersight: the camera is there: %s\n", source->info().name.c_str());
  }
  return source;
}

// The setup page (web.*), when asked for: the mailbox the loop publishes to, the token (printed
// once, written 0600), the server. A page that cannot start is a warning: the wearer keeps the
// guidance whatever happens to the fitter's page.
void StartWeb(const Config& config, const drivers::SourceInfo& info, Loop& loop, std::FILE* log,
              std::unique_ptr<FrameMailbox>& mailbox, std::unique_ptr<WebServer>& server) {
  std::FILE* out = log != nullptr ? log : stderr;
  const auto warn = [out](const std::string& why) {
    std::fprintf(out, "fingersight: warning: no setup page: %s\n", why.c_str());
  };
  const std::string path = config.web.token_file.empty() ? DefaultTokenFile(config.wearer.profile)
                                                         : config.web.token_file;
  if (path.empty()) {
    warn(
        "web.token_file: no path for the token (no $STATE_DIRECTORY, no wearer.profile to put "
        "it beside, no $XDG_RUNTIME_DIR): set web.token_file, e.g. --set "
        "web.token_file=$HOME/.fingersight-web-token");
    return;
  }
  Result<std::string> token = MakeToken();
  if (!token.ok()) return warn(token.status().message());
  if (Status s = WriteTokenFile(path, *token); !s.ok()) return warn(s.message());
  mailbox = std::make_unique<FrameMailbox>(info.width, info.height);
  WebOptions o;
  o.address = config.web.address;
  o.port = config.web.port;
  o.token = *token;
  o.view_token = config.web.view_token;
  o.stream_fps = config.web.stream_fps;
  o.log = log;
  o.profile = config.wearer.profile;
  o.target_min_area = config.vision.target.min_area;
  o.target_max_area = config.vision.target.max_area;
  Result<std::unique_ptr<WebServer>> started = WebServer::Start(o, *mailbox, loop.page_commands());
  if (!started.ok()) {
    mailbox.reset();
    return warn(started.status().message());
  }
  server = std::move(started.value());
  loop.set_mailbox(mailbox.get(), config.web.publish_every);
  const bool v6 = o.address.find(':') != std::string::npos;
  std::fprintf(out,
               "fingersight: setup page on http://%s%s%s:%d/ (view %s); action token %s (also in "
               "%s, mode 0600)\n",
               v6 ? "[" : "", o.address.c_str(), v6 ? "]" : "", server->port(),
               o.view_token ? "needs the token: /?token=TOKEN" : "open", token->c_str(),
               path.c_str());
  std::fflush(out);
}

// --hold-lines: the lines, turned off at the stop, stay requested until the time is up or a stop
// signal comes.
void HoldLines(const RunOptions& options, const std::atomic<bool>& stop) {
  if (options.hold_lines_s <= 0 || stop.load()) return;
  if (options.log != nullptr) {
    std::fprintf(options.log, "fingersight: holding every tactor line off for %.1f s\n",
                 options.hold_lines_s);
    std::fflush(options.log);
  }
  const int64_t until = MonotonicUs() + static_cast<int64_t>(options.hold_lines_s * 1e6);
  while (!stop.load() && MonotonicUs() < until) SleepUntilUs(MonotonicUs() + 10'000);
}

}  // namespace

Status OpenTactors(const Config& config, size_t record_capacity, Tactors& out) {
  if (config.tactors.backend == TactorBackend::kGpiod) {
    FS_TRY_ASSIGN(std::unique_ptr<drivers::GpiodTactors> gpio,
                  drivers::GpiodTactors::Open(config.tactors));
    out.name = gpio->chip_name();
    out.output = std::move(gpio);
    return {};
  }
  out.storage.resize(record_capacity);
  auto recorder = std::make_unique<drivers::RecordingTactors>(out.storage);
  out.recorder = recorder.get();
  out.output = std::move(recorder);
  out.name = "the recording backend";
  return {};
}

Result<std::unique_ptr<drivers::FrameSource>> OpenCameraSource(const Config& config) {
  drivers::CameraOptions camera = config.camera;
  camera.timeout_ms = StallMs(config);
  switch (config.camera.source) {
    case CameraSource::kFile: {
      FS_TRY_ASSIGN(
          std::unique_ptr<drivers::FrameSource> file,
          drivers::VideoFileSource::Open(camera.device, vision::kMaxWidth, vision::kMaxHeight,
                                         config.camera.fit_width, config.camera.fit_height));
      return file;
    }
    case CameraSource::kV4l2: {
      FS_TRY_ASSIGN(std::unique_ptr<drivers::FrameSource> v4l2, drivers::V4l2Source::Open(camera));
      return v4l2;
    }
    case CameraSource::kLibcamera:
      return drivers::OpenLibcameraFrameSource(camera);
  }
  return Status::InvalidArgument("camera.source: unknown source");
}

Status RunRing(const Config& config, const RunOptions& options, const std::atomic<bool>& stop) {
  if (options.loop_video && config.camera.source != CameraSource::kFile) {
    return Status::FailedPrecondition(
        "playing the video again needs camera.source = file (a live camera has no end)");
  }
  if (!options.edges.empty() && config.tactors.backend != TactorBackend::kRecording) {
    return Status::FailedPrecondition(
        "an edge log needs tactors.backend = recording (GPIO edges are not logged)");
  }
  // Tactors first, so a camera that fails to open still finds the lines requested and off.
  // The recording backend has room for about an hour of busy guidance.
  Tactors t;
  if (Status s = OpenTactors(config, size_t{1} << 18, t); !s.ok()) return s;
  drivers::TactorOutput* tactors = t.output.get();
  drivers::RecordingTactors* recorder = t.recorder;
  EmergencyOffScope armed(*tactors);

  // The voice, when asked for: a missing audio device is a warning (speech dropped), not a
  // reason to stop.
  std::unique_ptr<drivers::Voice> voice;
  if (config.voice.enabled) {
    FS_TRY_ASSIGN(voice, drivers::Voice::Open(config.voice));
    if (!voice->warning().empty() && options.log != nullptr) {
      std::fprintf(options.log, "fingersight: warning: %s\n", voice->warning().c_str());
    }
    voice->Start();
  }

  const bool is_file = config.camera.source == CameraSource::kFile;
  const int64_t origin_us = MonotonicUs();
  const int64_t run_for_us = static_cast<int64_t>(options.run_for_s * 1e6);
  ServiceObserver observer(options.log);
  // The edge log's pattern names and the summary's pulse widths asked for, for the wait and the
  // loop (about an hour of busy guidance): kept whenever the edges are recorded.
  std::vector<PatternStart> starts(recorder == nullptr ? 0 : size_t{1} << 16);
  size_t starts_waiting = 0;

  Result<std::unique_ptr<drivers::FrameSource>> opened = OpenCameraSource(config);
  if (!opened.ok() && !is_file && WorthWaitingFor(opened.status())) {
    opened = WaitForCamera(config, opened.status(), *tactors, origin_us, run_for_us, stop,
                           observer, voice.get(), options.log, starts, starts_waiting);
  }
  if (!opened.ok()) return opened.status();
  std::unique_ptr<drivers::FrameSource> source = std::move(opened.value());
  if (source == nullptr) {  // a stop signal or --for ended the wait
    observer.Stopping();
    tactors->AllOff(0);
    if (options.log != nullptr) {
      std::fprintf(options.log, "fingersight: stopped while waiting for the camera; all tactors off\n");
    }
    if (!options.edges.empty()) {
      FS_TRY(WriteEdgeLog(options.edges, recorder->edges(),
                          std::span<const PatternStart>(starts).first(starts_waiting)));
    }
    HoldLines(options, stop);
    return {};
  }
  const drivers::SourceInfo& info = source->info();

  std::vector<FrameRecord> records;
  if (!options.csv.empty()) {
    // Files: every frame. Live: the first 30 minutes at 30 fps.
    records.resize(info.frame_count > 0 ? static_cast<size_t>(info.frame_count) + 16 : 54000);
  }
  std::unique_ptr<Loop> loop;
  FS_TRY_ASSIGN(loop, Loop::Create(config, *source, *tactors, records,
                                   std::span(starts).subspan(starts_waiting)));
  loop->set_voice(voice.get());

  LoopOptions lo;
  lo.pace_at_fps = is_file;
  lo.restart_us = int64_t{config.camera.restart_ms} * 1000;
  lo.watchdog_us = int64_t{config.loop.watchdog_ms} * 1000;
  lo.run_for_us = run_for_us;
  lo.rewind_at_end = options.loop_video;
  lo.origin_us = origin_us;
  if (options.log != nullptr) {
    std::fprintf(options.log, "fingersight: guiding with %s, %dx%d at %.1f fps, tactors on %s\n",
                 info.name.c_str(), info.width, info.height, info.fps, t.name.c_str());
    if (!info.controls.empty()) {
      std::fprintf(options.log, "fingersight: camera controls: %s\n", info.controls.c_str());
    }
    // Only where real lines are driven: a replay on a desktop kernel needs no such warning.
    if (config.tactors.backend == TactorBackend::kGpiod) {
      if (const std::string kernel = RunningKernelPreemptionWarning(); !kernel.empty()) {
        std::fprintf(options.log, "fingersight: warning: %s\n", kernel.c_str());
      }
    }
  }
  // The wearer's button, when the board has one: a line that cannot be had is a warning, not a
  // reason to leave the wearer without guidance.
  std::unique_ptr<ButtonThread> button;
  if (config.button.line >= 0) {
    Result<std::unique_ptr<ButtonThread>> opened_button = ButtonThread::Open(config.button, *loop);
    if (opened_button.ok()) {
      button = std::move(opened_button.value());
      button->Start();
      if (options.log != nullptr) {
        std::fprintf(options.log,
                     "fingersight: button on %s line %d: short press pause/resume, long press "
                     "tool/reach mode, double press repeat\n",
                     button->chip_name().c_str(), config.button.line);
      }
    } else if (options.log != nullptr) {
      std::fprintf(options.log, "fingersight: warning: no button: %s\n",
                   opened_button.status().message().c_str());
    }
  }
  // The server stops when it goes out of scope, after the outputs are written (Stop() wakes
  // civetweb's master thread, so it takes about 0.1 s), and the lines are off before (Run()
  // returns with them off). Declared after the mailbox, so it stops before the mailbox goes.
  std::unique_ptr<FrameMailbox> mailbox;
  std::unique_ptr<WebServer> web;
  if (config.web.enabled) StartWeb(config, info, *loop, options.log, mailbox, web);
  const Status run = loop->Run(lo, stop, &observer);
  if (button != nullptr) button->Stop();
  if (voice != nullptr) voice->Stop();  // after the loop: it waits for the phrase playing
  observer.Stopping();
  tactors->AllOff(0);  // the loop did already; a second time costs nothing

  if (options.log != nullptr) {
    LogStopped(options.log, *loop);
    if (!info.controls.empty()) {
      std::fprintf(options.log, "fingersight: camera controls at the end: %s\n",
                   source->ControlsReport().c_str());
    }
  }
  if (!options.edges.empty()) {  // checked at the start: the recording backend is open
    const size_t logged = starts_waiting + loop->pattern_starts().size();
    if (Status s = WriteEdgeLog(options.edges, recorder->edges(),
                                std::span<const PatternStart>(starts).first(logged));
        !s.ok()) {
      return s;
    }
  }
  if (!options.csv.empty()) {
    const std::span<const FrameRecord> written(records.data(), loop->records_written());
    if (Status s = WriteFrameCsv(options.csv, written); !s.ok()) return s;
  }
  if (!options.summary.empty()) {
    const std::span<const FrameRecord> kept(records.data(), loop->records_written());
    const size_t logged = starts_waiting + loop->pattern_starts().size();
    FS_TRY(WriteRunSummary(options.summary, config, info, *loop, kept, recorder,
                           std::span<const PatternStart>(starts).first(logged), button.get()));
  }
  HoldLines(options, stop);
  return run;
}

Status SafeOff(const Config& config, double hold_lines_s) {
  if (config.tactors.backend != TactorBackend::kGpiod) return {};
  if (hold_lines_s <= 0) return drivers::GpiodTactors::SafeOff(config.tactors);
  // The same request SafeOff makes (the request itself drives the lines inactive), held a while
  // before the release.
  FS_TRY_ASSIGN(std::unique_ptr<drivers::GpiodTactors> lines,
                drivers::GpiodTactors::Open(config.tactors));
  SleepUntilUs(MonotonicUs() + static_cast<int64_t>(hold_lines_s * 1e6));
  return {};
}

bool ListCameras(std::FILE* out) {
  int found = 0;
  Result<std::vector<drivers::CameraDescription>> listed = drivers::ListLibcameraCameras();
  std::vector<drivers::CameraDescription> cameras;
  if (listed.ok()) cameras = std::move(listed.value());
  const Status& lc = listed.status();
  for (const drivers::CameraDescription& c : drivers::V4l2Source::List()) cameras.push_back(c);
  for (const drivers::CameraDescription& c : cameras) {
    std::fprintf(out, "%-10s %-28s %s\n", c.backend.c_str(), c.id.c_str(), c.description.c_str());
    // Which camera.* keys act on it (exposure, gain, white_balance, focus, frame_rate).
    std::fprintf(out, "%-10s %-28s can set: %s\n", "", "",
                 c.controls.empty() ? "none" : c.controls.c_str());
    ++found;
  }
  if (!lc.ok()) std::fprintf(out, "libcamera: %s\n", lc.message().c_str());
  if (found == 0) {
    std::fprintf(out,
                 "no cameras: libcamera sees none and there is no V4L2 capture device in /dev "
                 "(connect the camera; for a Pi camera check the ribbon and camera_auto_detect=1 "
                 "in /boot/firmware/config.txt; for USB check `dmesg`)\n");
  }
  return found > 0;
}

}  // namespace fs::firmware
