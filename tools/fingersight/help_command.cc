// fingersight help [COMMAND], version, the defaults in --help, and the nearest command to a
// mistyped one.
#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"

namespace fs::fingersight {
namespace {

// Edits (insert, delete, substitute) from a to b: small words, so the plain table.
size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

bool IsCommand(const CLI::App& app, const std::string& word) {
  for (const CLI::App* c : app.get_subcommands({})) {
    if (c->get_name() == word) return true;
  }
  return false;
}

std::string NearestCommand(const CLI::App& app, const std::string& word) {
  std::string best;
  size_t best_distance = word.size() / 2 + 1;  // further than this is another word
  for (const CLI::App* c : app.get_subcommands({})) {
    const size_t d = EditDistance(word, c->get_name());
    if (d < best_distance) {
      best_distance = d;
      best = c->get_name();
    }
  }
  return best;
}

void ShowDefaults(CLI::App& app) {
  for (CLI::App* command : app.get_subcommands({})) {
    for (CLI::Option* opt : command->get_options()) {
      if (opt->get_type_size() == 0) continue;  // a flag: off unless given
      opt->capture_default_str();
      std::string value = opt->get_default_str();
      opt->default_str("");  // CLI11 would print it as "INT=1" after the type: moved to the text
      // "" is "not given", and -1 this program's "not given" for numbers; a text that speaks
      // of its default already says it better.
      if (value.empty() || value == "[]" || value == "-1" ||
          opt->get_description().find("default") != std::string::npos) {
        continue;
      }
      if (value.size() >= 2 && value.front() == '[' && value.back() == ']') {
        value = value.substr(1, value.size() - 2);  // a list: 1,7,13
      }
      opt->description(opt->get_description() + " (default: " + value + ")");
    }
  }
}

Command AddVersion(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("version", "print the version (as --version)");
  return {cmd, [] {
            std::printf("fingersight %s\n", FS_VERSION);
            return 0;
          }};
}

Command AddHelp(CLI::App& app) {
  auto topic = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("help", "this list, or `help COMMAND` for one command's flags");
  cmd->add_option("command", *topic, "the command to explain");
  return {cmd, [&app, topic] {
            // The formatter itself: App::help() would describe the selected command, `help`.
            if (topic->empty()) {
              std::fputs(app.get_formatter()
                             ->make_help(&app, "fingersight", CLI::AppFormatMode::Normal)
                             .c_str(),
                         stdout);
              return 0;
            }
            for (const CLI::App* c : app.get_subcommands({})) {
              if (c->get_name() == *topic) {
                std::fputs(c->help("fingersight").c_str(), stdout);
                return 0;
              }
            }
            const std::string near = NearestCommand(app, *topic);
            return Fail("no command '" + *topic + "'" +
                        (near.empty() ? "" : " (did you mean " + near + "?)") +
                        "; `fingersight help` lists them");
          }};
}

}  // namespace fs::fingersight
