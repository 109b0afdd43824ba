// semloc: a 2D robot simulator with a built-in semantic localizer. See README.md and
// CONTRACT.md for the commands.
#include <iostream>

#include "apps/cli_common.h"
#include "worlds/input_error.h"

int main(int argc, char** argv) {
  CLI::App app{"semloc: simulate similar multi-room buildings and localize in them"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Show help for every command");
  semloc::cli::AddWorldCommands(app);
  semloc::cli::AddSimCommands(app);
  semloc::cli::AddBenchCommands(app);
  semloc::cli::AddLocalizeCommands(app);
  semloc::cli::AddMapCommands(app);
  semloc::cli::AddExperimentCommands(app);
  semloc::cli::AddScenarioCommands(app);
  semloc::cli::AddDemoCommands(app);
  semloc::cli::SetCommandLine(argc, argv);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message
    return e.get_exit_code() == 0 ? semloc::cli::kExitOk : semloc::cli::kExitBadInput;
  } catch (const semloc::cli::ExpectationFailed& e) {
    std::cerr << "semloc: " << e.what() << "\n";
    return semloc::cli::kExitExpectationFailed;
  } catch (const semloc::InputError& e) {
    std::cerr << "semloc: error: " << e.what() << "\n";
    return semloc::cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "semloc: failure: " << e.what() << "\n";
    return semloc::cli::kExitFailure;
  }
  return semloc::cli::kExitOk;
}
