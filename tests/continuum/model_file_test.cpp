// Model files: the canonical record reads back to the same keys, overrides apply, and bad input
// is one line naming the key.
#include "continuum/model_file.hpp"

#include <gtest/gtest.h>

namespace drumseg::continuum {

namespace {

const char* const kExamples[] = {"cahn_hilliard", "aranson_tsimring_oscillating", "aranson_tsimring_stationary",
                                 "core_mediated_arrest", "radial_core_arrest"};

TEST(ModelFile, CanonicalRecordReadsBackToTheSameKeys) {
  for (const char* name : kExamples) {
    const ModelFile f = read_model_file(std::string(DRUMSEG_SOURCE_DIR) + "/examples/continuum/" + name + ".toml",
                                        {"solver.method=arkode", "eta=-0.25"});
    const ModelFile back = parse_model_file(f.canonical_toml(), {}, "canonical");
    EXPECT_EQ(back.keys(), f.keys()) << name;
    EXPECT_EQ(back.solver.method, Method::arkode);
    EXPECT_EQ(back.make_model()->parameter_values()[kEta], -0.25);
  }
}

TEST(ModelFile, BadInputNamesTheKeyOnOneLine) {
  const std::string base = "model = \"cahn_hilliard\"\n[grid]\ncells = 16\n";
  auto message = [&](const std::string& text, const std::vector<std::string>& set = {}) {
    try {
      parse_model_file(text, set, "m.toml");
    } catch (const ModelFileError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message(base + "[solver]\nrtol = -1\n"), "m.toml: solver.rtol: must be > 0 (got -1.0)");
  EXPECT_EQ(message(base, {"xi=0"}), "--set xi: xi: must be > 0 (got 0.0)");
  EXPECT_EQ(message("model = \"radial_core\"\n[grid]\ncells = 16\n", {"core_fraction=1"}),
            "--set core_fraction: core_fraction: must be > 0 and < 1 (got 1.0)");
  EXPECT_EQ(message("chi = 1\n" + base), "m.toml: chi: unknown key (not a parameter of cahn_hilliard)");
  EXPECT_EQ(message(base + "[grid2]\n"), "m.toml: grid2: unknown section");
  EXPECT_EQ(message("degenerate_mobility = 1\n" + base), "m.toml: degenerate_mobility: expected true or false");
  EXPECT_NE(message("model = \"x\"\n").find("unknown model \"x\""), std::string::npos);
}

}  // namespace

}  // namespace drumseg::continuum
