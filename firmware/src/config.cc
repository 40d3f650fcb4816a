#include "fs/firmware/config.h"

#include <charconv>
#include <cmath>
#include <functional>
#include <limits>

#define TOML_EXCEPTIONS 0  // errors as values, like the rest of the runtime
#define TOML_HEADER_ONLY 1  // the shared library is built with exceptions (other ABI)
#include <toml++/toml.h>

namespace fs::firmware {
namespace {

// A key binds a name to a field through a setter that checks the range.
struct Binding {
  KeyInfo info;
  std::function<std::string(Config&, std::string_view)> set;
};

bool ParseInt(std::string_view text, long long& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

bool ParseNumber(std::string_view text, double& out) {
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end && std::isfinite(out);
}

template <class T>
Binding IntKey(std::string_view key, long long lo, long long hi, std::string_view help,
               T vision::AnalyzerParams::*group, auto field, bool odd = false) {
  return {{key, "int", help}, [=](Config& c, std::string_view text) -> std::string {
            long long v = 0;
            if (!ParseInt(text, v)) {
              return std::string(key) + ": '" + std::string(text) + "' is not an integer";
            }
            if (v < lo || v > hi || (odd && v % 2 == 0)) {
              return std::string(key) + ": " + std::string(text) + " is out of range (" +
                     (odd ? "odd, " : "") + std::to_string(lo) + ".." + std::to_string(hi) + ")";
            }
            (c.vision.*group).*field = static_cast<std::remove_reference_t<
                decltype((c.vision.*group).*field)>>(v);
            return {};
          }};
}

template <class T>
Binding NumberKey(std::string_view key, double lo, double hi, std::string_view help,
                  T vision::AnalyzerParams::*group, auto field) {
  return {{key, "number", help}, [=](Config& c, std::string_view text) -> std::string {
            double v = 0;
            if (!ParseNumber(text, v)) {
              return std::string(key) + ": '" + std::string(text) + "' is not a number";
            }
            if (v < lo || v > hi) {
              return std::string(key) + ": " + std::string(text) + " is out of range (" +
                     std::to_string(lo).substr(0, 4) + ".." + std::to_string(hi).substr(0, 4) +
                     ")";
            }
            (c.vision.*group).*field = v;
            return {};
          }};
}

const std::vector<Binding>& Bindings() {
  using vision::AnalyzerParams;
  using vision::TargetParams;
  using vision::ToolParams;
  constexpr auto tool = &AnalyzerParams::tool;
  constexpr auto target = &AnalyzerParams::target;
  static const std::vector<Binding> bindings = {
      IntKey("tool.n", 1, 128, "frames in the mean window", tool, &ToolParams::n),
      IntKey("tool.h", 0, 255, "stationary threshold |I - M| <= h", tool, &ToolParams::h),
      IntKey("tool.k", 1, 63, "opening square size", tool, &ToolParams::k, /*odd=*/true),
      {{"tool.hand", "right|left", "hand holding the tool (tip = farthest from its corner)"},
       [](Config& c, std::string_view text) -> std::string {
         if (text == "right") {
           c.vision.tool.hand = vision::Hand::kRight;
         } else if (text == "left") {
           c.vision.tool.hand = vision::Hand::kLeft;
         } else {
           return "tool.hand: '" + std::string(text) + "' is not right or left";
         }
         return {};
       }},
      IntKey("tool.block", 4, 320, "motion-test tile size (px at 640x480)", tool,
             &ToolParams::block),
      NumberKey("tool.min_moving_blocks", 0.0, 1.0, "fraction of tiles that must move", tool,
                &ToolParams::min_moving_blocks),
      NumberKey("tool.max_blob_fraction", 0.01, 1.0, "largest believable blob, share of frame",
                tool, &ToolParams::max_blob_fraction),
      IntKey("tool.min_blob_area", 0, 1 << 20, "smallest believable blob (px at 640x480)", tool,
             &ToolParams::min_blob_area),
      IntKey("tool.jump_px", 1, 2000, "tip jump rejected beyond this distance from the median",
             tool, &ToolParams::jump_px),
      IntKey("tool.history", 1, ToolParams::kMaxHistory, "raw tips in the jump median", tool,
             &ToolParams::history),
      IntKey("tool.hold_ms", 0, 60000, "how long an unreliable frame keeps the last tip", tool,
             &ToolParams::hold_ms),
      IntKey("target.y_min", 0, 255, "target colour: lowest luma", target, &TargetParams::y_min),
      IntKey("target.y_max", 0, 255, "target colour: highest luma", target, &TargetParams::y_max),
      IntKey("target.u_min", 0, 255, "target colour: lowest U (Cb)", target, &TargetParams::u_min),
      IntKey("target.u_max", 0, 255, "target colour: highest U (Cb)", target,
             &TargetParams::u_max),
      IntKey("target.v_min", 0, 255, "target colour: lowest V (Cr)", target, &TargetParams::v_min),
      IntKey("target.v_max", 0, 255, "target colour: highest V (Cr)", target,
             &TargetParams::v_max),
      IntKey("target.min_area", 0, 1 << 20, "smallest target (px at 640x480)", target,
             &TargetParams::min_area),
  };
  return bindings;
}

const Binding* FindBinding(std::string_view key) {
  for (const Binding& b : Bindings()) {
    if (b.info.key == key) return &b;
  }
  return nullptr;
}

std::string UnknownKey(std::string_view key) {
  std::string known;
  for (const Binding& b : Bindings()) {
    if (b.info.key.substr(0, b.info.key.find('.')) == key.substr(0, key.find('.'))) {
      known += known.empty() ? "" : ", ";
      known += b.info.key;
    }
  }
  return "unknown key '" + std::string(key) + "'" +
         (known.empty() ? std::string(" (see fingersight keys)") : " (known: " + known + ")");
}

// Flattens a TOML table into dotted keys and applies each scalar.
std::string ApplyTable(Config& config, const toml::table& table, const std::string& prefix,
                       const std::string& path) {
  for (const auto& [name, node] : table) {
    const std::string key = prefix.empty() ? std::string(name.str())
                                           : prefix + "." + std::string(name.str());
    const std::string where = path + ":" + std::to_string(node.source().begin.line) + ": ";
    if (const toml::table* sub = node.as_table()) {
      if (std::string e = ApplyTable(config, *sub, key, path); !e.empty()) return e;
      continue;
    }
    const Binding* binding = FindBinding(key);
    if (binding == nullptr) return where + UnknownKey(key);
    std::string text;
    if (const auto* i = node.as_integer()) {
      text = std::to_string(i->get());
    } else if (const auto* f = node.as_floating_point()) {
      if (binding->info.type == "int") return where + key + ": expected an integer, got a number";
      char buf[64];
      auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, f->get());
      text.assign(buf, ptr);
    } else if (const auto* s = node.as_string()) {
      if (binding->info.type == "int" || binding->info.type == "number") {
        return where + key + ": expected a " + std::string(binding->info.type) +
               ", got a string (remove the quotes)";
      }
      text = s->get();
    } else {
      return where + key + ": expected " + std::string(binding->info.type);
    }
    if (binding->info.type != "int" && binding->info.type != "number" && node.as_integer()) {
      return where + key + ": expected " + std::string(binding->info.type) + ", got a number";
    }
    if (std::string e = binding->set(config, text); !e.empty()) return where + e;
  }
  return {};
}

}  // namespace

const std::vector<KeyInfo>& Keys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> out;
    for (const Binding& b : Bindings()) out.push_back(b.info);
    return out;
  }();
  return keys;
}

std::string ApplySetting(Config& config, std::string_view key, std::string_view value) {
  const Binding* binding = FindBinding(key);
  if (binding == nullptr) return UnknownKey(key);
  return binding->set(config, value);
}

std::string ApplyAssignment(Config& config, std::string_view assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string_view::npos || eq == 0) {
    return "--set '" + std::string(assignment) + "': expected key=value, e.g. --set tool.h=13";
  }
  return ApplySetting(config, assignment.substr(0, eq), assignment.substr(eq + 1));
}

std::string LoadConfigFile(Config& config, const std::string& path) {
  toml::parse_result parsed = toml::parse_file(path);
  if (!parsed) {
    const toml::parse_error& err = parsed.error();
    if (!err.source().begin) {
      return path + ": " + std::string(err.description()) + " (check the --config path)";
    }
    return path + ":" + std::to_string(err.source().begin.line) + ": " +
           std::string(err.description()) + " (fix the TOML syntax)";
  }
  if (std::string e = ApplyTable(config, parsed.table(), "", path); !e.empty()) return e;
  return Validate(config);
}

std::string Validate(const Config& config) {
  if (const char* e = vision::CheckToolParams(config.vision.tool)) return e;
  const vision::TargetParams& t = config.vision.target;
  if (t.y_min > t.y_max) return "target.y_min must not exceed target.y_max";
  if (t.u_min > t.u_max) return "target.u_min must not exceed target.u_max";
  if (t.v_min > t.v_max) return "target.v_min must not exceed target.v_max";
  return {};
}

}  // namespace fs::firmware
