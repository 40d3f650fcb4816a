// The fingersight program's subcommands. Each Add*() declares one subcommand's flags on `app`
// and returns what runs it once the command line is parsed; the flags' values live in the
// returned closure. Every run returns the process's exit code and prints errors as one line.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <initializer_list>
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
// An output a flag names can be written: its folder exists and a file can be made in it (tried,
// so root is refused /proc too), and it is no folder itself. Checked before any work, so a typo
// costs no replay. "" (no output) is fine; "-" (stdout) only where `stdout_ok`.
Status CheckWritable(const std::string& path, const char* flag, bool stdout_ok = false);
// Each of `outputs` through CheckWritable, and at most one of them "-" (stdout).
struct Output {
  const std::string& path;
  const char* flag;
  bool stdout_ok = false;  // CSV and JSON: "-" writes them to stdout
};
Status CheckOutputs(std::initializer_list<Output> outputs);
// Whether any of `paths` is "-": the report for the person then goes to stderr, so stdout holds
// only the data.
bool AnyStdout(std::initializer_list<const std::string*> paths);
// --edges (an edge log) only goes with the recording backend: checked before any work.
Status CheckEdgesFlag(const std::string& edges, const firmware::Config& config);

// --fit WxH (bench, run): camera.fit_width and camera.fit_height, before the --set ones so a
// --set still wins. Errors name the flag and an example.
Status AddFitSettings(const std::string& fit, ConfigFlags& flags);
// A video too large for the runtime (kOutOfRange from opening it) names --fit as its fix, in
// the commands that have the flag; any other status is returned as it is.
Status NameFitFlag(Status status);
// A GPIO backend that failed on a machine with no GPIO chip at all: the fix is the recording
// backend, so the message says how to pick it. Any other status is returned as it is.
Status NameRecordingBackend(Status status, const firmware::Config& config);

// The configuration those flags name, through firmware::LoadConfig (errors name "--set").
Result<firmware::Config> LoadConfig(const ConfigFlags& flags);

}  // namespace fs::fingersight
