#include "fs/firmware/run.h"

#include <cmath>
#include <memory>
#include <vector>

#include "fs/drivers/gpiod_tactors.h"
#include "fs/drivers/libcamera_loader.h"
#include "fs/drivers/v4l2_source.h"
#include "fs/drivers/video_file_source.h"
#include "fs/firmware/clock.h"
#include "fs/firmware/loop.h"
#include "fs/firmware/output_files.h"
#include "fs/firmware/pulse_stats.h"
#include "fs/firmware/safety.h"
#include "fs/firmware/service.h"
#include "fs/firmware/summary.h"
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
                       const drivers::RecordingTactors* recorder) {
  Json j = SummaryHead("run", info, config, loop.counters().frames);
  if (!records.empty()) j["perception"] = PerceptionJson(records);
  CounterRegistry counters;
  loop.RegisterCounters(counters);
  j["counters"] = CountersJson(counters);
  j["timing_ms"] = {{"wait", DurationsMsJson(loop.wait_ns())},
                    {"process", DurationsMsJson(loop.process_ns())},
                    {"interval", DurationsMsJson(loop.interval_ns())}};
  if (recorder != nullptr) {
    j["pulses"] = PulsesJson(
        MeasurePulses(recorder->edges(), NominalPulseWidthsMs(config), loop.stopped_us()));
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
      "%llu overruns, %llu stalls, %llu restarts; processing median %.2f ms, p99 "
      "%.2f ms; all tactors off\n",
      StopSignal() != 0 ? " by signal" : "", static_cast<unsigned long long>(c.frames),
      static_cast<unsigned long long>(c.cues), static_cast<unsigned long long>(c.dropped),
      static_cast<unsigned long long>(c.late_frames), static_cast<unsigned long long>(c.overruns),
      static_cast<unsigned long long>(c.stalls), static_cast<unsigned long long>(c.restarts),
      static_cast<double>(loop.process_ns().Quantile(0.5)) / 1e6,
      static_cast<double>(loop.process_ns().Quantile(0.99)) / 1e6);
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
          drivers::VideoFileSource::Open(camera.device, vision::kMaxWidth, vision::kMaxHeight));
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

  FS_TRY_ASSIGN(std::unique_ptr<drivers::FrameSource> source, OpenCameraSource(config));
  const drivers::SourceInfo& info = source->info();
  const bool is_file = config.camera.source == CameraSource::kFile;

  std::vector<FrameRecord> records;
  if (!options.csv.empty()) {
    // Files: every frame. Live: the first 30 minutes at 30 fps.
    records.resize(info.frame_count > 0 ? static_cast<size_t>(info.frame_count) + 16 : 54000);
  }
  std::unique_ptr<Loop> loop;
  FS_TRY_ASSIGN(loop, Loop::Create(config, *source, *tactors, records));

  LoopOptions lo;
  lo.pace_at_fps = is_file;
  lo.restart_us = int64_t{config.camera.restart_ms} * 1000;
  lo.watchdog_us = int64_t{config.loop.watchdog_ms} * 1000;
  lo.run_for_us = static_cast<int64_t>(options.run_for_s * 1e6);
  lo.rewind_at_end = options.loop_video;
  ServiceObserver observer(options.log);
  if (options.log != nullptr) {
    std::fprintf(options.log, "fingersight: guiding with %s, %dx%d at %.1f fps, tactors on %s\n",
                 info.name.c_str(), info.width, info.height, info.fps, t.name.c_str());
    if (!info.controls.empty()) {
      std::fprintf(options.log, "fingersight: camera controls: %s\n", info.controls.c_str());
    }
  }
  const Status run = loop->Run(lo, stop, &observer);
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
    if (Status s = WriteEdgeLog(options.edges, recorder->edges()); !s.ok()) return s;
  }
  if (!options.csv.empty()) {
    const std::span<const FrameRecord> written(records.data(), loop->records_written());
    if (Status s = WriteFrameCsv(options.csv, written); !s.ok()) return s;
  }
  if (!options.summary.empty()) {
    const std::span<const FrameRecord> kept(records.data(), loop->records_written());
    FS_TRY(WriteRunSummary(options.summary, config, info, *loop, kept, recorder));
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
