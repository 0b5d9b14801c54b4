#pragma once

// A test options struct for common/fields.h and cli/field_flags.h: adding a member and one line
// in Fields is all it takes for the field to be checked, written, read, bound to a flag and to a
// config key (tests/common/fields_test.cc, tests/cli/field_flags_test.cc).

#include "common/enum_names.h"
#include "common/fields.h"

#include <cstdint>
#include <string>
#include <vector>

namespace idvo::testing {

IDVO_ENUM(Align, (kNone, "none"), (kSe3, "se3"), (kSim3, "sim3"), (kFourDof, "4dof"));
IDVO_ENUM_ALIASES(Align, (kFourDof, "posyaw"));

struct Inner {
  int depth = 3;
  Align align = Align::kSe3;
  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(Inner, depth).Range(1, 8).Help("Depth"));
    v(IDVO_FIELD(Inner, align).Legacy(Align::kNone).Help("Alignment"));
  }
};

struct Demo {
  std::string input;
  double weight = 0.5;
  double rate = 1e-3;
  int64_t steps = 10;
  bool verbose = false;
  bool smooth = true;
  uint64_t seed = 1;
  std::vector<std::string> names = {"a", "b"};
  Inner inner;
  int threads = 0;
  bool secret = false;
  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(Demo, input).Required().Help("Input file"));
    v(IDVO_FIELD(Demo, weight).AtLeast(0.0).Help("A weight"));
    v(IDVO_FIELD(Demo, rate).Flag("--lr").Above(0.0).Below(1.0).Unit("1/iteration"));
    v(IDVO_FIELD(Demo, steps).AtLeast(0).Legacy(5));
    v(IDVO_FIELD(Demo, verbose));
    v(IDVO_FIELD(Demo, smooth).Flag("--no-smooth").Negated());
    v(IDVO_FIELD(Demo, seed));
    v(IDVO_FIELD(Demo, names));
    v(IDVO_FIELD(Demo, inner));
    v(IDVO_FIELD(Demo, threads).AtLeast(0).PerInvocation());
    v(IDVO_FIELD(Demo, secret).NotRecorded());
  }
};

// How a record's shape can differ from the struct's (the pose settings of `evaluate pose`):
// another key, a nested struct recorded inline, a null for an empty string, a yes/no flag,
// and the flags' groups.
struct Fit {
  size_t first_n = 0;
  Align up = Align::kNone;
  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(Fit, first_n).Key("fit_first").Flag("--fit-first"));
    v(IDVO_FIELD(Fit, up).Group("Other"));
  }
};

struct Shaped {
  std::string note;
  bool aligned = false;
  Fit fit;
  std::vector<std::string> files;
  template <typename Visit>
  static void Fields(Visit&& v) {
    v(IDVO_FIELD(Shaped, files).Flag("-f,--file").Repeated().NotRecorded());
    v(IDVO_FIELD(Shaped, note).NullWhenEmpty().Group("Inputs"));
    v(IDVO_FIELD(Shaped, aligned).YesNo().Group("Inputs"));
    v(IDVO_FIELD(Shaped, fit).Inline().Group("Fit"));
  }
};

}  // namespace idvo::testing
