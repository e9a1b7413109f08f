#include "commands.hpp"
namespace rocksweep::cli {
void registerSweepCommands(CLI::App&) {}
}  // namespace rocksweep::cli
