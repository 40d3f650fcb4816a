// fingersight keys: every config key, from the one key table.
#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

#include "commands.h"

namespace fs::fingersight {
namespace {

// Columns kept narrow enough for the meaning to start at a fixed place and wrap there: a longer
// list of choices moves into the meaning instead of pushing it right, and the default column is
// as wide as the widest default (the four tactors' flags), a longer one (a path) on a line of
// its own.
constexpr size_t kTypeWidth = 19;
constexpr size_t kMaxDefaultWidth = 24;
constexpr size_t kLineWidth = 120;

// `text` broken at spaces into lines of at most `width` (a longer word gets a line of its own).
std::vector<std::string> Wrap(std::string_view text, size_t width) {
  std::vector<std::string> lines;
  std::string line;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(' ', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view word = text.substr(start, end - start);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    if (!line.empty()) line += ' ';
    line += word;
    start = end + 1;
  }
  if (!line.empty() || lines.empty()) lines.push_back(line);
  return lines;
}

}  // namespace

Command AddKeys(CLI::App& app) {
  CLI::App* cmd =
      app.add_subcommand("keys", "list every config key with its type and default value");
  return {cmd, [] {
            const firmware::Config defaults;
            const auto values = firmware::KeyValues(defaults);
            const std::vector<firmware::KeyInfo>& keys = firmware::Keys();
            const auto shown = [&](size_t i) {
              return keys[i].type == "string" ? "\"" + values[i].second + "\"" : values[i].second;
            };
            size_t key_w = 3;
            size_t default_w = 7;
            for (size_t i = 0; i < keys.size(); ++i) {
              key_w = std::max(key_w, keys[i].key.size());
              default_w = std::max(default_w, std::min(kMaxDefaultWidth, shown(i).size()));
            }
            const size_t meaning_at = key_w + 2 + kTypeWidth + 2 + default_w + 2;
            const size_t meaning_w = kLineWidth > meaning_at + 30 ? kLineWidth - meaning_at : 30;
            std::printf("%-*s  %-*s  %-*s  %s\n", static_cast<int>(key_w), "key",
                        static_cast<int>(kTypeWidth), "type", static_cast<int>(default_w),
                        "default", "meaning");
            for (size_t i = 0; i < keys.size(); ++i) {
              std::string type(keys[i].type);
              std::string meaning(keys[i].help);
              if (type.size() > kTypeWidth) {
                meaning = "one of " + type + ": " + meaning;
                type = "choice";
              }
              const std::string value = shown(i);
              std::vector<std::string> lines = Wrap(meaning, meaning_w);
              if (value.size() > default_w) lines.insert(lines.begin(), "");
              char head[256];
              std::snprintf(head, sizeof head, "%-*s  %-*s  %-*s  %s", static_cast<int>(key_w),
                            std::string(keys[i].key).c_str(), static_cast<int>(kTypeWidth),
                            type.c_str(), static_cast<int>(default_w), value.c_str(),
                            lines[0].c_str());
              std::string first(head);
              first.erase(first.find_last_not_of(' ') + 1);
              std::printf("%s\n", first.c_str());
              for (size_t l = 1; l < lines.size(); ++l) {
                std::printf("%*s%s\n", static_cast<int>(meaning_at), "", lines[l].c_str());
              }
            }
            return 0;
          }};
}

}  // namespace fs::fingersight
