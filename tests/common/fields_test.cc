#include "common/fields.h"

#include "common/enum_names.h"
#include "tests/demo_options.h"
#include "tests/test_support.h"

#include <gtest/gtest.h>

#include <sstream>

namespace idvo {
namespace {

using testing::Align;
using testing::Demo;

IDVO_ENUM(Single, (kOnly, "only"));

TEST(EnumNames, NameValueAndListFromOneDeclaration) {
  EXPECT_EQ(EnumName(Align::kSe3), "se3");
  EXPECT_EQ(EnumName(Align::kFourDof), "4dof");  // a name need not be an identifier
  EXPECT_EQ(EnumFromName<Align>("sim3"), Align::kSim3);
  EXPECT_FALSE(EnumFromName<Align>("SIM3").has_value());  // names are exact
  EXPECT_EQ(EnumNames<Align>(), (std::vector<std::string>{"none", "se3", "sim3", "4dof"}));
  EXPECT_EQ(EnumNameList<Align>(), "none, se3, sim3 or 4dof");
  EXPECT_EQ(EnumNameList<Single>(), "only");
  EXPECT_EQ(Align{}, Align::kNone);  // the first is the value-initialised one
  std::ostringstream out;
  out << Align::kSim3;
  EXPECT_EQ(out.str(), "sim3");
  for (const auto& e : EnumEntries<Align>()) EXPECT_EQ(EnumFromName<Align>(e.name), e.value);
  static_assert(kIsDescribedEnum<Align>);
  static_assert(!kIsDescribedEnum<int>);
}

TEST(EnumNames, ParseNamesTheValidOnesInOneLine) {
  EXPECT_EQ(ParseEnum<Align>("4dof", "--align"), Align::kFourDof);
  try {
    ParseEnum<Align>("se(3)", "--align");
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--align must be none, se3, sim3 or 4dof (got \"se(3)\")");
  }
}

TEST(EnumNames, AliasesAreReadAndNeverWrittenOrListed) {
  EXPECT_EQ(EnumFromName<Align>("posyaw"), Align::kFourDof);
  EXPECT_EQ(ParseEnumName<Align>("posyaw", "alignment"), Align::kFourDof);
  EXPECT_EQ(EnumName(Align::kFourDof), "4dof");
  EXPECT_EQ(EnumNameList<Align>(), "none, se3, sim3 or 4dof");  // messages list the names
  EXPECT_EQ(EnumNames<Align>(), (std::vector<std::string>{"none", "se3", "sim3", "4dof"}));
  ASSERT_EQ(EnumAliases<Align>().size(), 1u);
  EXPECT_STREQ(EnumAliases<Align>()[0].name, "posyaw");
  EXPECT_EQ(EnumAliases<Align>()[0].value, Align::kFourDof);
  EXPECT_TRUE(EnumAliases<Single>().empty());
}

std::string CheckMessage(const Demo& d) {
  try {
    CheckFields(d);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Fields, CheckFollowsTheDeclaredRangesAndNamesTheFlag) {
  Demo d;
  d.input = "x";
  EXPECT_EQ(CheckMessage(d), "");
  d.weight = -0.1;
  EXPECT_EQ(CheckMessage(d), "--weight must be a finite number >= 0 (got -0.10000000000000001)");
  d.weight = std::nan("");
  EXPECT_EQ(CheckMessage(d).rfind("--weight must be a finite number >= 0", 0), 0u);
  d.weight = 0.0;  // the bound itself is valid
  EXPECT_EQ(CheckMessage(d), "");
  d.rate = 1.0;
  EXPECT_EQ(CheckMessage(d), "--lr must be a finite number in (0, 1) (got 1)");
  d.rate = 0.5;
  d.steps = -1;
  EXPECT_EQ(CheckMessage(d), "--steps must be an integer >= 0 (got -1)");
  d.steps = 0;
  d.inner.depth = 9;  // nested structs are checked too
  EXPECT_EQ(CheckMessage(d), "--depth must be an integer in [1, 8] (got 9)");
  d.inner.depth = 1;
  d.input.clear();
  EXPECT_EQ(CheckMessage(d), "--input is required");
}

TEST(Fields, JsonOutAndInRoundTripsEveryRecordedField) {
  Demo d;
  d.input = "in.txt";
  d.weight = 0.25;
  d.steps = 7;
  d.verbose = true;
  d.smooth = false;
  d.seed = 18446744073709551615ULL;
  d.names = {"x"};
  d.inner.align = Align::kFourDof;
  d.secret = true;
  const nlohmann::json j = FieldsToJson(d);
  EXPECT_EQ(j.at("inner").at("align"), "4dof");  // by name, nested as an object
  EXPECT_EQ(j.at("seed").get<uint64_t>(), d.seed);
  EXPECT_FALSE(j.contains("secret"));
  EXPECT_EQ(j.size(), 10u);
  Demo back;
  ReadFields(j, &back, "options.json");
  EXPECT_EQ(FieldsToJson(back), j);
  EXPECT_FALSE(back.secret);
}

TEST(Fields, ReadingFillsMissingFieldsAndRefusesWrongTypesWithTheFile) {
  Demo d;
  ReadFields(nlohmann::json{{"input", "a"}, {"inner", nlohmann::json::object()}}, &d, "r.json");
  EXPECT_EQ(d.steps, 5);     // its Legacy() value
  EXPECT_EQ(d.weight, 0.5);  // no Legacy(): kept
  EXPECT_EQ(d.inner.align, Align::kNone);
  EXPECT_EQ(d.inner.depth, 3);
  testing::ExpectInputError(
      [&] {
        ReadFields(nlohmann::json{{"weight", 1}}, &d, "r.json");
      },
      "r.json:", "lack \"input\"");
  testing::ExpectInputError(
      [&] {
        ReadFields(nlohmann::json{{"input", "a"}, {"weight", "heavy"}}, &d, "r.json");
      },
      "r.json:", "\"weight\" has the wrong type");
  testing::ExpectInputError(
      [&] {
        ReadFields(nlohmann::json{{"input", "a"}, {"steps", 2.5}}, &d, "r.json");
      },
      "r.json:", "\"steps\" has the wrong type");
  testing::ExpectInputError(
      [&] {
        ReadFields(nlohmann::json{{"input", "a"}, {"seed", -1}}, &d, "r.json");
      },
      "r.json:",
      "\"seed\" has the wrong type");  // unsigned: no wrap-around
  testing::ExpectInputError(
      [&] {
        ReadFields(nlohmann::json{{"input", "a"}, {"inner", {{"align", "se(3)"}}}}, &d, "r.json");
      },
      "r.json:", "\"align\" must be none, se3, sim3 or 4dof");
  testing::ExpectInputError([&] { ReadFields(nlohmann::json::array(), &d, "r.json"); },
                            "r.json:", "not a JSON object");
}

TEST(Fields, PerInvocationFieldsComeFromTheCommand) {
  Demo record, now;
  record.threads = 1;
  record.weight = 0.1;
  now.threads = 8;
  now.weight = 0.9;
  CopyPerInvocationFields(now, &record);
  EXPECT_EQ(record.threads, 8);
  EXPECT_EQ(record.weight, 0.1);
}

// The record's shape may differ from the struct's: another key, a nested struct recorded in
// the parent's object, null for an empty string; reading takes the same shape back.
TEST(Fields, KeysInlineStructsAndNullsShapeTheRecord) {
  testing::Shaped s;
  s.fit.first_n = 7;
  s.fit.up = Align::kSim3;
  const nlohmann::json j = FieldsToJson(s);
  EXPECT_EQ(
      j, nlohmann::json::parse(R"({"note": null, "aligned": false, "fit_first": 7, "up": "sim3"})"))
      << j.dump();
  testing::Shaped read;
  read.note = "stale";
  ReadFields(j, &read, "r.json");
  EXPECT_EQ(read.note, "");  // null: empty
  EXPECT_EQ(read.fit.first_n, 7u);
  EXPECT_EQ(read.fit.up, Align::kSim3);
  s.note = "given";
  EXPECT_EQ(FieldsToJson(s)["note"], "given");
  // An alias is read as its value.
  ReadFields(nlohmann::json::parse(R"({"up": "posyaw"})"), &read, "r.json");
  EXPECT_EQ(read.fit.up, Align::kFourDof);
}

}  // namespace
}  // namespace idvo
