#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/engine/version.hpp>

#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"rocksweep: DEM rock-breakage parameter sweeps and rockfall design charts"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rocksweep engine model ") + rocksweep::engine::kModelVersion);
  rocksweep::cli::registerSimulateCommand(app);
  rocksweep::cli::registerCalibrateCommand(app);
  rocksweep::cli::registerValidateCommand(app);
  rocksweep::cli::registerSweepCommands(app);
  rocksweep::cli::registerMergeCommand(app);
  rocksweep::cli::registerResultsCommands(app);
  rocksweep::cli::registerStudyCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;  // bad command line is bad input
  } catch (const rocksweep::common::InputError& e) {
    std::cerr << "rocksweep: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rocksweep: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
