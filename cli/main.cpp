#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/suggest.hpp>
#include <rocksweep/engine/version.hpp>

#include <iostream>
#include <optional>
#include <string>
#include <vector>

namespace {

std::vector<CLI::App*> allSubcommands(CLI::App& app) {
  return app.get_subcommands([](CLI::App*) { return true; });
}

// "did you mean" for the two typos CLI11 reports least helpfully: an unknown command ("A
// subcommand is required") and an unknown option of a known command ("arguments were not
// expected"). nullopt when neither applies: CLI11's own message is kept.
std::optional<std::string> diagnose(CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (auto* s : allSubcommands(app))
    if (!s->get_group().empty()) names.push_back(s->get_name());
  int at = 1;
  while (at < argc && argv[at][0] == '-') ++at;
  if (at >= argc) return std::nullopt;
  const std::string word = argv[at];
  CLI::App* sub = nullptr;
  for (auto* s : allSubcommands(app))
    if (s->get_name() == word) sub = s;
  if (!sub) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    return "unknown command '" + word + "'" + rocksweep::common::didYouMean(word, names) + "; commands: " + list +
           " (rocksweep --help)";
  }
  std::vector<std::string> options{"--help"};
  for (const CLI::Option* o : sub->get_options())
    for (const auto& l : o->get_lnames()) options.push_back("--" + l);
  for (int i = at + 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--") break;
    if (a.rfind("--", 0) != 0) continue;
    a = a.substr(0, a.find('='));
    bool known = false;
    for (const auto& o : options) known = known || o == a;
    if (!known)
      return "unknown option '" + a + "' for '" + word + "'" + rocksweep::common::didYouMean(a, options) + " (rocksweep " + word +
             " --help)";
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rocksweep: DEM rock-breakage parameter sweeps and rockfall design charts"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // every option's default shows in --help
  app.set_version_flag("--version", std::string("rocksweep engine model ") + rocksweep::engine::kModelVersion);
  rocksweep::cli::registerSimulateCommand(app);
  rocksweep::cli::registerCalibrateCommand(app);
  rocksweep::cli::registerValidateCommand(app);
  rocksweep::cli::registerSweepCommands(app);
  rocksweep::cli::registerMergeCommand(app);
  rocksweep::cli::registerResultsCommands(app);
  rocksweep::cli::registerReportCommand(app);
  rocksweep::cli::registerStudyCommands(app);
  rocksweep::cli::registerCompletionCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (const auto why = diagnose(app, argc, argv)) {
      std::cerr << "rocksweep: error: " << *why << "\n";
    } else {
      app.exit(e);
    }
    return 2;  // bad command line is bad input
  } catch (const rocksweep::common::InputError& e) {
    std::cerr << "rocksweep: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rocksweep: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
