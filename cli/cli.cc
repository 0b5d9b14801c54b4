#include "cli/cli.h"

#include "cli/commands.h"
#include "common/error.h"
#include "common/file_io.h"
#include "common/log.h"
#include "common/version.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <memory>
#include <ostream>
#include <set>

namespace idvo::cli {

namespace {

// The TOML/INI reader, without the sections of the commands named (handed over to the binary
// that runs them, which checks them): an item goes when its section starts with one of them.
class ConfigSkipping : public CLI::ConfigBase {
 public:
  explicit ConfigSkipping(std::set<SectionPath> skipped) : skipped_(std::move(skipped)) {}
  std::vector<CLI::ConfigItem> from_config(std::istream& input) const override {
    std::vector<CLI::ConfigItem> items = CLI::ConfigBase::from_config(input);
    items.erase(std::remove_if(items.begin(), items.end(),
                               [this](const CLI::ConfigItem& item) {
                                 for (const SectionPath& path : skipped_) {
                                   if (item.parents.size() >= path.size() &&
                                       std::equal(path.begin(), path.end(), item.parents.begin()))
                                     return true;
                                 }
                                 return false;
                               }),
                items.end());
    return items;
  }

 private:
  std::set<SectionPath> skipped_;
};

// CLI11's "INI was not able to parse evaluate.pose.alignn" as one line naming the file, the
// section and the key.
std::string ConfigErrorLine(const CLI::App& app, const std::string& what) {
  const std::string prefix = "INI was not able to parse ";
  if (what.rfind(prefix, 0) != 0) return what;
  std::string file = "--config";
  if (const CLI::Option* config = app.get_config_ptr(); config != nullptr) {
    if (!config->results().empty()) file = config->results().front();
  }
  const std::string item = what.substr(prefix.size());
  const size_t dot = item.rfind('.');
  const std::string section = dot == std::string::npos ? "" : item.substr(0, dot);
  const std::string key = dot == std::string::npos ? item : item.substr(dot + 1);
  if (key == "++" || key == "--") {
    return file + ": unknown section [" + section +
           "] (sections name a command: [train], [evaluate.pose], ...)";
  }
  if (section.empty()) {
    return file + ": the key \"" + key +
           "\" is outside any section (put it under the command's section, e.g. "
           "[evaluate.pose])";
  }
  std::string command = section;
  for (char& c : command) c = c == '.' ? ' ' : c;
  return file + ": unknown key \"" + key + "\" in section [" + section +
         "] (the keys are the flags of idvo " + command + " without their dashes)";
}

}  // namespace

namespace {
std::vector<std::string> g_arguments;
}  // namespace

const std::vector<std::string>& CurrentArguments() { return g_arguments; }

int RunCliWith(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
               const DataStages* data, const ModelCommands& model) {
  g_arguments = args;
  SetActiveDataHooks(data == nullptr ? nullptr : &data->hooks);
  CLI::App app{
      "idvo: iDVO monocular visual odometry for road vehicles: data pipeline, trainer "
      "and evaluation with the community's exact protocols",
      "idvo"};
  app.set_version_flag("--version", std::string("idvo ") + kVersion);
  bool quiet = false;
  bool verbose = false;
  app.add_flag("-q,--quiet", quiet, "Print only results and errors");
  app.add_flag("-v,--verbose", verbose, "Print debugging detail on stderr");
  app.require_subcommand(1);
  // Flags can also come from a TOML/INI file: `[evaluate.pose]` then `align = "none"`;
  // flags on the command line override it.
  app.set_config("--config", "", "Read flags from a TOML/INI file (sections name the subcommand)");
  // A key or section the commands do not know is an error, not silently the default (a typo
  // such as `alignn = "none"` would otherwise run with the default alignment). Subcommands
  // inherit it when they are added below. The sections of commands this binary hands over
  // are left to the binary that runs them, which checks them.
  app.allow_config_extras(CLI::config_extras_mode::error);
  const bool model_built_in = model.add_train && model.add_infer;
  const std::set<SectionPath> skipped = HandedOverSections(data != nullptr, model_built_in);
  if (!skipped.empty()) app.config_formatter(std::make_shared<ConfigSkipping>(skipped));

  CommandRunner runner;
  const CommandRunnerSlot select = [&runner](CommandRunner r) { runner = std::move(r); };

  // The table of subcommands (a command this binary lacks is a stand-in handing it over).
  const auto data_command = [&](CLI::App* parent, AddCommand DataStages::*add,
                                const std::vector<HandedOverCommand>& table, const char* name) {
    if (data != nullptr) return (data->*add)(parent, select);
    AddHandOverCommands(parent, {{name, SummaryOf(table, name), Binary::kData}}, args, select);
  };
  data_command(&app, &DataStages::add_synth, DataCommands(), "synth");
  data_command(&app, &DataStages::add_prepare, DataCommands(), "prepare");
  data_command(&app, &DataStages::add_inspect, DataCommands(), "inspect");
  if (model_built_in) {
    model.add_train(&app, select);
    model.add_infer(&app, select);
  } else {
    AddHandOverCommands(&app, ModelCommandTable(), args, select);
  }
  CLI::App* evaluate = app.add_subcommand("evaluate", "Score any method's poses or depth");
  evaluate->require_subcommand(1);
  AddEvaluatePoseCommand(evaluate, select);
  data_command(evaluate, &DataStages::add_evaluate_depth, DataEvaluateCommands(), "depth");
  AddEvaluateBatchCommand(evaluate, select);
  data_command(evaluate, &DataStages::add_evaluate_presets, DataEvaluateCommands(), "presets");
  data_command(&app, &DataStages::add_report, DataCommands(), "report");
  AddVersionCommand(&app, select);

  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ConfigError& e) {
    err << "idvo: error: " << PrintableLine(ConfigErrorLine(app, e.what())) << "\n";
    return 2;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e, out, err);  // --help, --version
    // CLI11's failure message, with the flag's value made printable (it may be megabytes of a
    // binary file given by mistake).
    err << PrintableLine(e.what()) << "\nRun with --help for more information.\n";
    return 2;
  }
  SetLogLevel(quiet ? LogLevel::kQuiet : verbose ? LogLevel::kDebug : LogLevel::kInfo);
  if (!runner) {
    err << "idvo: error: no command given (see idvo --help)\n";
    return 2;
  }
  // Every file the command reads is noted: none of its outputs may replace one.
  const InputScope inputs;
  if (const CLI::Option* config = app.get_config_ptr(); config != nullptr && config->count() > 0)
    for (const std::string& file : config->results()) NoteInput(file);
  try {
    return runner(out);
  } catch (const InputError& e) {
    err << "idvo: error: " << PrintableLine(e.what()) << "\n";
    return 1;
  } catch (const std::filesystem::filesystem_error& e) {
    // The file system refused something (a symbolic link loop in a dataset tree, a folder
    // without permission): about the user's files, not a bug, so one line naming the path.
    const std::string path = e.path1().empty() ? std::string("file system") : e.path1().string();
    err << "idvo: error: " << PrintableLine(path + ": " + e.code().message()) << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "idvo: internal error: " << PrintableLine(e.what()) << "\n";
    return 3;
  }
}

}  // namespace idvo::cli
