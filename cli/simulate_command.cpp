#include "commands.hpp"
namespace rocksweep::cli {
void registerSimulateCommand(CLI::App&) {}
}  // namespace rocksweep::cli
