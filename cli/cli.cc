#include "cli/cli.h"

#include "cli/commands.h"
#include "common/error.h"
#include "common/log.h"
#include "common/version.h"

#include <CLI/CLI.hpp>

#include <exception>
#include <ostream>

namespace idvo::cli {

int RunCli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
           const ModelCommands& model) {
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

  CommandRunner runner;
  const CommandRunnerSlot select = [&runner](CommandRunner r) { runner = std::move(r); };

  // The table of subcommands. Later stages add theirs here.
  AddSynthCommand(&app, select);
  AddPrepareCommand(&app, select);
  AddInspectCommand(&app, select);
  if (model.add_train && model.add_infer) {
    model.add_train(&app, select);
    model.add_infer(&app, select);
  } else {
    AddModelHandOverCommands(&app, args, select);
  }
  CLI::App* evaluate = app.add_subcommand("evaluate", "Score any method's poses or depth");
  evaluate->require_subcommand(1);
  AddEvaluatePoseCommand(evaluate, select);
  AddEvaluateDepthCommand(evaluate, select);
  AddEvaluateBatchCommand(evaluate, select);
  AddEvaluatePresetsCommand(evaluate, select);
  AddReportCommand(&app, select);
  AddVersionCommand(&app, select);

  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e, out, err);
    return code == 0 ? 0 : 2;
  }
  SetLogLevel(quiet ? LogLevel::kQuiet : verbose ? LogLevel::kDebug : LogLevel::kInfo);
  if (!runner) {
    err << "idvo: error: no command given (see idvo --help)\n";
    return 2;
  }
  try {
    return runner(out);
  } catch (const InputError& e) {
    err << "idvo: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    err << "idvo: internal error: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace idvo::cli
