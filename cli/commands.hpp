#pragma once
#include <CLI/CLI.hpp>

// Each register function adds its subcommands to the one `rocksweep` executable; the owning
// module's file (cli/<name>_command(s).cpp) holds the option parsing and calls into the library.
namespace rocksweep::cli {
void registerSimulateCommand(CLI::App& app);    // simulate
void registerCalibrateCommand(CLI::App& app);   // calibrate (drop-weight test)
void registerValidateCommand(CLI::App& app);    // validate (paper Table 3)
void registerSweepCommands(CLI::App& app);      // plan, run, status, export, check
void registerMergeCommand(CLI::App& app);       // merge (shard stores)
void registerResultsCommands(CLI::App& app);    // charts, predict
void registerReportCommand(CLI::App& app);      // report (one HTML file)
void registerStudyCommands(CLI::App& app);      // convergence, stability
void registerCompletionCommand(CLI::App& app);  // completion (bash completion script)
}  // namespace rocksweep::cli
