// Shared pieces of the semloc CLI: exit codes (CONTRACT.md) and command registration.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <stdexcept>
#include <string>

namespace semloc::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitExpectationFailed = 3;

// Thrown when a scenario expectation failed (exit status 3) after the results were written.
struct ExpectationFailed : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Each command group adds its subcommands to the app and sets the callback that runs them.
// The callback throws InputError for bad input; main maps exceptions to exit codes.
void AddWorldCommands(CLI::App& app);
void AddSimCommands(CLI::App& app);
void AddBenchCommands(CLI::App& app);
void AddLocalizeCommands(CLI::App& app);
void AddMapCommands(CLI::App& app);
void AddExperimentCommands(CLI::App& app);
void AddScenarioCommands(CLI::App& app);
void AddDemoCommands(CLI::App& app);

// The command line as typed (arguments joined by spaces, quoted where they need it), for
// reports that say which command produced them.
void SetCommandLine(int argc, char** argv);
const std::string& CommandLine();

}  // namespace semloc::cli
