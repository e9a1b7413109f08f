#include "commands.hpp"
namespace rocksweep::cli {
void registerValidateCommand(CLI::App&) {}
}  // namespace rocksweep::cli
