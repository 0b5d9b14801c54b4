#include "cli/field_flags.h"

#include "tests/demo_options.h"
#include "tests/test_support.h"

#include <CLI/CLI.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

namespace idvo::cli {
namespace {

using testing::Align;
using testing::Demo;

// The test options struct's fields are flags and config keys without code of their own.
struct DemoCommand {
  CLI::App app{"test"};
  CLI::App* run = nullptr;
  Demo parsed;
  SettingOverlay<Demo> overlay;
  DemoCommand() {
    app.set_config("--config");
    run = app.add_subcommand("run");
    AddFieldFlags(run, &parsed, &overlay);
  }
  void Parse(std::vector<std::string> args) {
    std::reverse(args.begin(), args.end());  // CLI11 takes them last first
    app.parse(args);
  }
};

TEST(FieldFlags, EveryDeclaredFieldIsAFlag) {
  DemoCommand c;
  c.Parse({"run", "--input",   "in.txt",      "--weight",  "0.25", "--lr",    "0.5",   "--steps",
           "3",   "--verbose", "--no-smooth", "--seed",    "7",    "--names", "x,y,z", "--depth",
           "4",   "--align",   "4dof",        "--threads", "2",    "--secret"});
  const Demo& d = c.parsed;
  EXPECT_EQ(d.input, "in.txt");
  EXPECT_EQ(d.weight, 0.25);
  EXPECT_EQ(d.rate, 0.5);
  EXPECT_EQ(d.steps, 3);
  EXPECT_TRUE(d.verbose);
  EXPECT_FALSE(d.smooth);
  EXPECT_EQ(d.seed, 7u);
  EXPECT_EQ(d.names, (std::vector<std::string>{"x", "y", "z"}));
  EXPECT_EQ(d.inner.depth, 4);  // a nested struct's flags join the parent's
  EXPECT_EQ(d.inner.align, Align::kFourDof);
  EXPECT_EQ(d.threads, 2);
  EXPECT_TRUE(d.secret);
  const std::string help = c.run->help();
  EXPECT_NE(help.find("A weight"), std::string::npos) << help;
  EXPECT_NE(help.find("[1/iteration]"), std::string::npos) << help;       // the unit
  EXPECT_NE(help.find("none,se3,sim3,4dof"), std::string::npos) << help;  // the enum's names
}

TEST(FieldFlags, RequiredFieldsAndEnumNamesAreEnforced) {
  DemoCommand missing;
  EXPECT_THROW(missing.Parse({"run"}), CLI::RequiredError);
  DemoCommand bad;
  EXPECT_THROW(bad.Parse({"run", "--input", "a", "--align", "se(3)"}), CLI::ValidationError);
  DemoCommand type;
  EXPECT_THROW(type.Parse({"run", "--input", "a", "--steps", "many"}), CLI::ParseError);
}

TEST(FieldFlags, ConfigKeysAreTheFlagsAndFlagsWin) {
  idvo::testing::TempDir dir;
  const std::string config =
      dir.Write("c.toml",
                "[run]\ninput = \"from_config\"\nweight = 2.5\nalign = \"sim3\"\nno-smooth = true\n"
                "names = [\"p\", \"q\"]\n");
  DemoCommand c;
  c.Parse({"--config", config, "run", "--weight", "1.5"});
  EXPECT_EQ(c.parsed.input, "from_config");
  EXPECT_EQ(c.parsed.weight, 1.5);
  EXPECT_EQ(c.parsed.inner.align, Align::kSim3);
  EXPECT_FALSE(c.parsed.smooth);
  EXPECT_EQ(c.parsed.names, (std::vector<std::string>{"p", "q"}));
}

// A preset applied after parsing keeps every flag the user gave (train --preset, evaluate
// pose --preset): the overlay copies exactly those back.
TEST(FieldFlags, GivenFlagsRefineAPreset) {
  DemoCommand c;
  c.Parse({"run", "--input", "a", "--depth", "6", "--no-smooth"});
  Demo preset = c.parsed;
  preset.weight = 9.0;  // what a preset sets
  preset.inner.depth = 2;
  preset.smooth = true;
  c.overlay.Apply(c.parsed, &preset);
  EXPECT_EQ(preset.weight, 9.0);  // not given: the preset's
  EXPECT_EQ(preset.inner.depth, 6);
  EXPECT_FALSE(preset.smooth);
}

// Groups, yes/no flags, enum aliases and a filter (`evaluate batch` takes some input flags of
// `evaluate pose` only).
TEST(FieldFlags, GroupsYesNoAliasesAndAFilter) {
  CLI::App app{"test"};
  testing::Shaped parsed;
  AddFieldFlags(&app, &parsed, static_cast<SettingOverlay<testing::Shaped>*>(nullptr),
                [](const std::string& flag, const std::string& group) {
                  return group != "Inputs" || flag == "--aligned";
                });
  std::vector<std::string> args = {"--aligned", "yes", "--fit-first", "3",      "--up",
                                   "posyaw",    "-f",  "a,b.txt",     "--file", "c.txt"};
  std::reverse(args.begin(), args.end());
  app.parse(args);
  EXPECT_TRUE(parsed.aligned);
  // A short name beside the long one; a repeated list keeps commas inside its items.
  EXPECT_EQ(parsed.files, (std::vector<std::string>{"a,b.txt", "c.txt"}));
  EXPECT_EQ(parsed.fit.first_n, 3u);
  EXPECT_EQ(parsed.fit.up, testing::Align::kFourDof);                     // an alias
  EXPECT_EQ(app.help().find("posyaw"), std::string::npos) << app.help();  // listed: names only
  EXPECT_EQ(app.get_option_no_throw("--note"), nullptr);                  // filtered out
  EXPECT_EQ(app.get_option("--aligned")->get_group(), "Inputs");
  EXPECT_EQ(app.get_option("--fit-first")->get_group(), "Fit");  // the nested struct's group
  EXPECT_EQ(app.get_option("--up")->get_group(), "Other");       // unless a field names its own
  CLI::App bad{"test"};
  testing::Shaped other;
  AddFieldFlags(&bad, &other);
  std::vector<std::string> maybe = {"maybe", "--aligned"};  // last first
  EXPECT_THROW(bad.parse(maybe), CLI::ValidationError);
}

}  // namespace
}  // namespace idvo::cli
