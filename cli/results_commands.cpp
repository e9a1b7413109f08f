#include "commands.hpp"
namespace rocksweep::cli {
void registerResultsCommands(CLI::App&) {}
}  // namespace rocksweep::cli
