// The fingersight program's subcommands. Each Add*() declares one subcommand's flags on `app`
// and returns what runs it once the command line is parsed; the flags' values live in the
// returned closure. Every run returns the process's exit code and prints errors as one line.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "fs/base/status.h"
#include "fs/firmware/config.h"

namespace fs::fingersight {

struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;
};

Command AddBench(CLI::App& app);
Command AddRun(CLI::App& app);
Command AddSafeOff(CLI::App& app);
Command AddStudy(CLI::App& app);
Command AddSweep(CLI::App& app);
Command AddCalibrate(CLI::App& app);
Command AddListCameras(CLI::App& app);
Command AddKeys(CLI::App& app);
Command AddHelp(CLI::App& app);
Command AddVersion(CLI::App& app);

// Every subcommand's option that has a default says it in its help text, "(default: 90)". Call
// once every option is declared, before parsing (the defaults are the variables' values then).
void ShowDefaults(CLI::App& app);

// Whether `word` names one of `app`'s subcommands.
bool IsCommand(const CLI::App& app, const std::string& word);
// The subcommand of `app` nearest to a mistyped `word` (a few edits away), or "" when none is.
std::string NearestCommand(const CLI::App& app, const std::string& word);

// "fingersight: <message>" on stderr; returns the exit code 1.
int Fail(const std::string& message);
int Fail(const Status& status);

// The flags every subcommand that reads a configuration shares.
struct ConfigFlags {
  std::string file;
  std::vector<std::string> sets;
};
// --config FILE and --set KEY=VALUE (repeatable) on `command`.
void AddConfigFlags(CLI::App& command, ConfigFlags& flags, const char* config_help,
                    const char* set_help);
// An output a flag names can be written: its folder exists and is writable, and it is no folder
// itself. Checked before any work, so a typo costs no replay. "" (no output) is fine.
Status CheckWritable(const std::string& path, const char* flag);
// --edges (an edge log) only goes with the recording backend: checked before any work.
Status CheckEdgesFlag(const std::string& edges, const firmware::Config& config);

// The configuration those flags name, through firmware::LoadConfig (errors name "--set").
Result<firmware::Config> LoadConfig(const ConfigFlags& flags);

}  // namespace fs::fingersight
