#include "commands.hpp"
namespace rocksweep::cli {
void registerStudyCommands(CLI::App&) {}
}  // namespace rocksweep::cli
