#include "commands.hpp"

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/suggest.hpp>
#include <rocksweep/engine/version.hpp>

#include <cctype>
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

// The command word of argv (a known subcommand), or "" before one is given.
std::string commandWord(CLI::App& app, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '-') continue;
    for (auto* s : allSubcommands(app))
      if (s->get_name() == argv[i]) return argv[i];
    return "";
  }
  return "";
}

// CLI11's own messages ("--db is required", "Could not convert: --x = 70cm", "--workers: Value 0
// not in range 1 to 4096", "The following argument was not expected: x") in the one form
// "WHERE: WHAT", WHERE being the option, argument or command.
std::string reword(const CLI::ParseError& e, CLI::App& app, const std::string& command) {
  const std::string msg = e.what();
  const std::string where_command = command.empty() ? "COMMAND" : command;
  auto lower = [](std::string s) {
    if (!s.empty()) s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
    return s;
  };
  if (dynamic_cast<const CLI::RequiredError*>(&e)) {
    const std::string suffix = " is required";
    if (msg.size() > suffix.size() && msg.compare(msg.size() - suffix.size(), suffix.size(), suffix) == 0) {
      const std::string name = msg.substr(0, msg.size() - suffix.size());
      if (name == "A subcommand") return "COMMAND: required";
      return name + ": required";
    }
    return where_command + ": " + lower(msg);
  }
  if (dynamic_cast<const CLI::ConversionError*>(&e)) {
    const std::string head = "Could not convert: ";
    const auto eq = msg.find(" = ");
    if (msg.rfind(head, 0) == 0 && eq != std::string::npos) {
      const std::string name = msg.substr(head.size(), eq - head.size());
      std::string type;
      if (CLI::App* sub = command.empty() ? nullptr : app.get_subcommand(command))
        for (const CLI::Option* o : sub->get_options())
          if (o->check_name(name)) type = o->get_type_name();
      const bool whole = type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0;
      return name + ": '" + msg.substr(eq + 3) + "' is not " + (whole ? "a whole number" : "a plain number in the option's unit");
    }
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e)) {
    const auto colon = msg.find(": ");
    const std::string args = colon == std::string::npos ? msg : msg.substr(colon + 2);
    return where_command + ": unexpected argument" + (args.find(' ') == std::string::npos ? " '" : "s '") + args + "'";
  }
  // "NAME: WHAT" already (ValidationError, ArgumentMismatch and the like) when NAME is an option.
  if (const auto colon = msg.find(": "); colon != std::string::npos && msg[0] == '-')
    return msg.substr(0, colon) + ": " + lower(msg.substr(colon + 2));
  return where_command + ": " + lower(msg);
}

}  // namespace

int main(int argc, char** argv) {
  // Named, so that usage lines (and the man page made from them) say "rocksweep", not argv[0].
  CLI::App app{"rocksweep: DEM rock-breakage parameter sweeps and rockfall design charts", "rocksweep"};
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
  // A required option has no default: help shows "REQUIRED", not the C++ initial value "=0".
  for (CLI::App* sub : allSubcommands(app))
    for (CLI::Option* o : sub->get_options())
      if (o->get_required()) o->default_str("");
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
      const std::string command = commandWord(app, argc, argv);
      std::cerr << "rocksweep: error: " << reword(e, app, command) << " (rocksweep " << (command.empty() ? "" : command + " ")
                << "--help)\n";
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
