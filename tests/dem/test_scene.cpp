#include "dem/scene.hpp"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace drumseg::dem {
namespace {

const std::string kRoot = DRUMSEG_SOURCE_DIR;

// The message of the SceneError that parsing `text` raises ("" when it parses).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {},
                     const std::string& origin = "x.toml") {
  try {
    parse_scene(text, overrides, origin);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, DefaultsOfAnEmptyScene) {
  Scene s = parse_scene("", {}, "empty.toml");
  Scene d;
  EXPECT_EQ(to_toml(s), to_toml(d));
  EXPECT_EQ(s.seed, 1u);
  EXPECT_DOUBLE_EQ(s.drum.radius, 0.096);
  EXPECT_EQ(s.contact.scaling, Scaling::consistent);
  EXPECT_EQ(s.contact.tangential, Tangential::implicit);
  EXPECT_EQ(s.drum.axis, Axis::caps);
  EXPECT_TRUE(s.drum.caps_rotate);
  EXPECT_DOUBLE_EQ(s.cap_friction_small(), s.friction.SW);
  EXPECT_DOUBLE_EQ(s.cap_friction_large(), s.friction.LW);
}

TEST(Scene, PartialSceneKeepsOtherDefaults) {
  Scene s = parse_scene("seed = 9\n[drum]\nlength = 1\n[friction]\nS_cap = 0.0\n", {}, "p.toml");
  EXPECT_EQ(s.seed, 9u);
  EXPECT_DOUBLE_EQ(s.drum.length, 1.0);  // an integer is accepted for a float key
  EXPECT_DOUBLE_EQ(s.drum.radius, 0.096);
  EXPECT_DOUBLE_EQ(s.cap_friction_small(), 0.0);
  EXPECT_DOUBLE_EQ(s.cap_friction_large(), 0.5);
}

class ExampleScene : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleScene, LoadsAndRoundTrips) {
  Scene s = load_scene(kRoot + "/" + GetParam(), {});
  EXPECT_FALSE(s.source_text.empty());
  Scene back = parse_scene(to_toml(s), {}, "canonical");
  EXPECT_EQ(to_toml(back), to_toml(s));
  EXPECT_EQ(scene_keys(back), scene_keys(s));
}

INSTANTIATE_TEST_SUITE_P(Files, ExampleScene,
                         ::testing::Values("examples/run_a.toml", "examples/run_b.toml",
                                           "examples/run_c.toml", "examples/demo.toml",
                                           "tests/scenes/tiny.toml", "tests/scenes/periodic.toml"));

TEST(Scene, ExampleValuesMatchThePaper) {
  Scene a = load_scene(kRoot + "/examples/run_a.toml", {});
  Scene b = load_scene(kRoot + "/examples/run_b.toml", {});
  Scene c = load_scene(kRoot + "/examples/run_c.toml", {});
  EXPECT_EQ(a.grains.n_small + a.grains.n_large, 50040);
  EXPECT_DOUBLE_EQ(a.drum.length, 1.60);
  EXPECT_DOUBLE_EQ(a.friction.SL, 0.5);
  EXPECT_EQ(b.grains.n_small + b.grains.n_large, 13050);
  EXPECT_DOUBLE_EQ(b.friction.SS, 0.6);
  EXPECT_DOUBLE_EQ(c.friction.SS, 0.3);
  EXPECT_DOUBLE_EQ(c.friction.LL, 0.6);
  EXPECT_DOUBLE_EQ(c.friction.SL, 0.45);
  EXPECT_DOUBLE_EQ(c.friction.SW, 0.5);
  EXPECT_EQ(b.slice_count(), 83);
  Scene p = load_scene(kRoot + "/tests/scenes/periodic.toml", {});
  EXPECT_EQ(p.drum.axis, Axis::periodic);
}

TEST(Scene, RoundTripOfNonDefaultValues) {
  Scene s;
  s.seed = 123456789012345ull;
  s.drum.rotation_rate = -0.3;
  s.drum.axis = Axis::periodic;
  s.drum.caps_rotate = false;
  s.contact.scaling = Scaling::exact_restitution;
  s.contact.tangential = Tangential::explicit_;
  s.contact.restitution = 0.1 + 0.2;  // not exactly representable: checks full precision
  s.friction.L_cap = 0.25;
  s.time.dt_fraction = 1.0 / 7.0;
  s.time.allow_unstable = true;
  s.fill.settle_energy = 1.234567890123e-11;
  s.output.slices = 17;
  s.output.label_bins = 5;
  Scene back = parse_scene(to_toml(s), {}, "canonical");
  EXPECT_EQ(to_toml(back), to_toml(s));
  EXPECT_EQ(back.contact.restitution, s.contact.restitution);
  EXPECT_EQ(back.time.dt_fraction, s.time.dt_fraction);
  EXPECT_EQ(back.fill.settle_energy, s.fill.settle_energy);
  EXPECT_EQ(back.seed, s.seed);
  EXPECT_EQ(back.contact.tangential, Tangential::explicit_);
  EXPECT_FALSE(back.drum.caps_rotate);
}

TEST(Scene, SceneKeysLiterals) {
  auto keys = scene_keys(Scene{});
  ASSERT_FALSE(keys.empty());
  EXPECT_EQ(keys.front(), (std::pair<std::string, std::string>{"seed", "1"}));
  auto has = [&](const std::string& k, const std::string& v) {
    for (const auto& kv : keys)
      if (kv.first == k) return kv.second == v;
    return false;
  };
  EXPECT_TRUE(has("drum.radius", "0.096"));
  EXPECT_TRUE(has("contact.scaling", "\"consistent\""));
  EXPECT_TRUE(has("contact.tangential", "\"implicit\""));
  EXPECT_TRUE(has("drum.caps_rotate", "true"));
  EXPECT_TRUE(has("output.label_bins", "3"));
  EXPECT_TRUE(has("time.rotations", "100.0"));
  EXPECT_EQ(std::string(name(Tangential::explicit_)), "explicit");
}

TEST(Scene, Overrides) {
  Scene s = parse_scene("[drum]\nradius = 0.05\n",
                        {"drum.radius=0.07", "drum.axis=periodic", "contact.scaling=\"as_printed\"",
                         "drum.caps_rotate=false", "seed=3", "output.slices = 40", "time.rotations=2"},
                        "o.toml");
  EXPECT_DOUBLE_EQ(s.drum.radius, 0.07);
  EXPECT_EQ(s.drum.axis, Axis::periodic);
  EXPECT_EQ(s.contact.scaling, Scaling::as_printed);
  EXPECT_FALSE(s.drum.caps_rotate);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.output.slices, 40);
  EXPECT_DOUBLE_EQ(s.time.rotations, 2.0);
  // The original text verbatim, then the overrides as comments.
  EXPECT_EQ(s.source_text.rfind("[drum]\nradius = 0.05\n# overrides (--set):\n# drum.radius=0.07\n", 0), 0u);
}

TEST(Scene, OverrideErrorsNameTheOverride) {
  std::string e = error_of("", {"drum.bogus=1"});
  EXPECT_NE(e.find("--set drum.bogus: drum.bogus: unknown key"), std::string::npos) << e;
  e = error_of("", {"drum.radius=-1"});
  EXPECT_NE(e.find("--set drum.radius: drum.radius: must be > 0 (got -1.0)"), std::string::npos) << e;
  e = error_of("", {"drum.radius0.05"});
  EXPECT_NE(e.find("drum.radius0.05"), std::string::npos) << e;
  EXPECT_NE(e.find("--set"), std::string::npos) << e;
  e = error_of("", {"nosuch.key=1"});
  EXPECT_NE(e.find("--set nosuch: nosuch: unknown section"), std::string::npos) << e;
  e = error_of("", {"grains.n_small=2.5"});
  EXPECT_NE(e.find("grains.n_small: expected an integer (got float)"), std::string::npos) << e;
}

TEST(Scene, SliceCount) {
  Scene s;
  EXPECT_EQ(s.slice_count(), 83);  // 0.40 / 4.8e-3 = 83.3
  s.drum.length = 0.15;
  EXPECT_EQ(s.slice_count(), 31);
  s.drum.length = 1e-3;
  EXPECT_EQ(s.slice_count(), 1);
  s.output.slices = 12;
  EXPECT_EQ(s.slice_count(), 12);
}

TEST(Scene, MissingFile) {
  try {
    load_scene("/nonexistent/dir/none.toml", {});
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/none.toml: cannot read scene file");
  }
}

TEST(Scene, FileErrorsNameTheFile) {
  std::string e = error_of("[drum]\nradius = -1\n", {}, "examples/run_b.toml");
  EXPECT_EQ(e, "examples/run_b.toml: drum.radius: must be > 0 (got -1.0)");
}

struct BadScene {
  const char* label;
  const char* text;
  const char* expected;  // a substring of the message: the key path and reason
};

class BadSceneTest : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadSceneTest, RejectedWithKeyPathOnOneLine) {
  const BadScene& b = GetParam();
  std::string e = error_of(b.text, {}, "bad.toml");
  ASSERT_FALSE(e.empty()) << b.label << " parsed";
  EXPECT_EQ(e.rfind("bad.toml", 0), 0u) << e;
  EXPECT_NE(e.find(b.expected), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
}

const BadScene kBadScenes[] = {
    {"unknown_key", "[friction]\nSX = 0.5\n", "bad.toml: friction.SX: unknown key"},
    {"unknown_top_key", "speed = 2\n", "bad.toml: speed: unknown key"},
    {"unknown_section", "[walls]\nmu = 1\n", "bad.toml: walls: unknown section"},
    {"wrong_type", "[drum]\nlength = \"long\"\n", "drum.length: expected a number (got string)"},
    {"int_as_float", "seed = 1.5\n", "seed: expected an integer (got float)"},
    {"bool_type", "[time]\nallow_unstable = 1\n", "time.allow_unstable: expected a boolean"},
    {"negative_radius", "[drum]\nradius = -1\n", "drum.radius: must be > 0 (got -1.0)"},
    {"zero_length", "[drum]\nlength = 0\n", "drum.length: must be > 0"},
    {"fill_too_high", "[drum]\nfill_fraction = 0.6\n", "drum.fill_fraction: must be > 0 and < 0.5"},
    {"bad_enum", "[contact]\nscaling = \"foo\"\n",
     "contact.scaling: must be one of as_printed, consistent, exact_restitution (got \"foo\")"},
    {"enum_type", "[drum]\naxis = 1\n", "drum.axis: expected a string"},
    {"nan", "[contact]\nk0 = nan\n", "contact.k0: must be finite"},
    {"inf_rotation", "[drum]\nrotation_rate = inf\n", "drum.rotation_rate: must be finite"},
    {"large_below_small", "[grains]\nlarge_radius = 1e-3\n", "grains.large_radius: must be >="},
    {"drum_too_thin", "[drum]\nradius = 0.009\n", "drum.radius: must be > 2 x grains.large_radius"},
    {"friction_negative", "[friction]\nSL = -0.1\n", "friction.SL: must be >= 0 and <= 10"},
    {"cap_negative", "[friction]\nS_cap = -0.5\n", "friction.S_cap: must be >= 0"},
    {"dt_fraction_zero", "[time]\ndt_fraction = 0\n", "time.dt_fraction: must be > 0 and <= 1"},
    {"dt_fraction_two", "[time]\ndt_fraction = 2\n", "time.dt_fraction: must be > 0 and <= 1"},
    {"skin_too_large", "[neighbour]\nskin = 0.01\n", "neighbour.skin: must be > 0 and <= 2 x"},
    {"one_count", "[grains]\nn_small = 100\n", "grains.n_large: give both"},
    {"too_many_grains", "[drum]\nradius = 0.02\nlength = 0.02\n[grains]\nn_small = 800\nn_large = 100\n",
     "grains.n_small: too many grains for the drum"},
    {"negative_count", "[grains]\nn_large = -3\n", "grains.n_large: must be >= 0"},
    {"syntax_error_line", "[drum]\nradius = 0.1\nlength = = 2\n", "bad.toml:3:"},
    {"section_as_value", "drum = 3\n", "bad.toml: drum: expected a section ([drum]) (got integer)"},
    {"value_as_section", "[drum.radius]\nx = 1\n", "drum.radius: expected a number (got table)"},
    {"core_fraction_one", "[output]\ncore_fraction = 1.0\n", "output.core_fraction: must be > 0 and < 1"},
    {"slices_negative", "[output]\nslices = -2\n", "output.slices: must be >= 0"},
    {"label_bins_zero", "[output]\nlabel_bins = 0\n", "output.label_bins: must be >= 1"},
    {"restitution_zero", "[contact]\nrestitution = 0\n", "contact.restitution: must be > 0 and <= 1"},
    {"insert_fraction", "[fill]\ninsert_solid_fraction = 0.6\n", "fill.insert_solid_fraction"},
    {"sample_interval", "[output]\nsample_interval = 0\n", "output.sample_interval: must be > 0"},
    {"gravity_negative", "[drum]\ngravity = -9.81\n", "drum.gravity: must be >= 0"},
    {"nested_unknown", "[drum.extra]\nx = 1\n", "drum.extra: unknown key"},
    {"spring_stiffness_zero", "[contact]\ntangential = \"spring\"\nspring_stiffness_ratio = 0\n",
     "contact.spring_stiffness_ratio: must be > 0 and <= 10"},
    {"spring_damping_negative", "[contact]\ntangential = \"spring\"\nspring_damping_ratio = -0.1\n",
     "contact.spring_damping_ratio: must be >= 0 and <= 10"},
    {"spring_key_without_spring", "[contact]\nspring_stiffness_ratio = 0.5\n",
     "contact.spring_stiffness_ratio: applies only with contact.tangential = \"spring\""},
};

INSTANTIATE_TEST_SUITE_P(Cases, BadSceneTest, ::testing::ValuesIn(kBadScenes),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(Scene, SyntaxErrorGivesLineAndColumn) {
  std::string e = error_of("seed = 1\n\n[drum]\nradius = 0.1 0.2\n", {}, "x.toml");
  EXPECT_EQ(e.rfind("x.toml:4:", 0), 0u) << e;
}

TEST(Scene, TheSpringLawsKeysShowUnderItAlone) {
  // Under the other laws a scene's text and keys are as before the spring law existed (their run
  // files stay bitwise the same); under it, its two keys round-trip.
  const auto has = [](const std::string& toml) { return toml.find("spring_stiffness_ratio") != std::string::npos; };
  EXPECT_FALSE(has(to_toml(parse_scene("", {}, "a.toml"))));
  const Scene spring = parse_scene("[contact]\ntangential = \"spring\"\nspring_stiffness_ratio = 0.5\n", {}, "b.toml");
  EXPECT_TRUE(has(to_toml(spring)));
  EXPECT_EQ(parse_scene(to_toml(spring), {}, "c.toml").contact.spring_stiffness_ratio, 0.5);
  EXPECT_EQ(spring.contact.spring_damping_ratio, 2.0 / 7.0);
}

}  // namespace
}  // namespace drumseg::dem
