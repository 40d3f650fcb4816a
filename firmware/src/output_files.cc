#include "fs/firmware/output_files.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace fs::firmware {
namespace {

// Opens `path` ("-": stdout), lets `write` fill it, and reports open and write failures the same
// way for every output file.
template <class Write>
Status WriteFile(const std::string& path, Write write) {
  if (path == kStdoutPath) {
    write(stdout);
    if (std::fflush(stdout) != 0 || std::ferror(stdout) != 0) {
      return Status::DataLoss("cannot write to stdout: write failed (is the pipe closed?)");
    }
    return {};
  }
  std::FILE* out = std::fopen(path.c_str(), "w");
  if (out == nullptr) {
    const int err = errno;
    return Status::FromErrno(err, "cannot write " + path + ": " + std::strerror(err) +
                                      " (check that its directory exists and is writable)");
  }
  write(out);
  const bool failed = std::ferror(out) != 0;
  if (std::fclose(out) != 0 || failed) {
    return Status::DataLoss("cannot write " + path + ": write failed (disk full?)");
  }
  return {};
}

}  // namespace

Status WriteEdgeLog(const std::string& path, std::span<const drivers::Edge> edges,
                    std::span<const PatternStart> starts) {
  return WriteFile(path, [edges, starts](std::FILE* out) {
    std::fputs("t_us,tactor,state,pattern\n", out);
    size_t s = 0;  // both are in time order: the pattern of an edge is the last start before it
    for (const drivers::Edge& e : edges) {
      while (s < starts.size() && starts[s].t_us <= e.t_us) ++s;
      const char* pattern = s > 0 ? CueName(static_cast<Cue>(starts[s - 1].cue)) : "none";
      std::fprintf(out, "%lld,%s,%d,%s\n", static_cast<long long>(e.t_us), TactorName(e.line),
                   e.on ? 1 : 0, pattern);
    }
  });
}

Status WriteFrameCsv(const std::string& path, std::span<const FrameRecord> records,
                     std::span<const double> err_px) {
  return WriteFile(path, [records, err_px](std::FILE* out) {
    std::fputs(
        "frame,tool,tip_x,tip_y,held,target,target_x,target_y,target_area,contact,motion,cue,state,"
        "reason",
        out);
    std::fputs(err_px.empty() ? "\n" : ",err_px\n", out);
    for (size_t i = 0; i < records.size(); ++i) {
      const FrameRecord& r = records[i];
      const bool tool = r.tool != vision::ToolState::kNone;
      const bool held = r.tool == vision::ToolState::kHeld;
      std::fprintf(out, "%d,%d,%d,%d,%d,", r.frame, tool ? 1 : 0, tool ? r.tip.x : -1,
                   tool ? r.tip.y : -1, held ? 1 : 0);
      if (r.target) {
        std::fprintf(out, "1,%.1f,%.1f,%d,", r.target_x, r.target_y, r.target_area);
      } else {
        std::fputs("0,-1,-1,0,", out);
      }
      std::fprintf(out, "%d,%s,%s,%s,%s", r.contact ? 1 : 0, MotionName(r.motion), CueName(r.cue),
                   CueName(r.state), vision::Describe(r.reason));
      if (!err_px.empty()) {
        const double e = i < err_px.size() ? err_px[i] : -1.0;
        if (e >= 0) {
          std::fprintf(out, ",%.3f", e);
        } else {
          std::fputs(",-1", out);
        }
      }
      std::fputc('\n', out);
    }
  });
}

Status WriteText(const std::string& path, const std::string& text) {
  return WriteFile(path, [&text](std::FILE* out) { std::fputs(text.c_str(), out); });
}

}  // namespace fs::firmware
