#include "commands.hpp"
namespace rocksweep::cli {
void registerCalibrateCommand(CLI::App&) {}
}  // namespace rocksweep::cli
