#include "core/errors.hpp"
#include "core/options.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

using namespace skelseg;
using skelseg::test::config_error;

namespace {

enum class Mode { Fast, Exact };

struct Inner {
    double ratio = 0.25;
};

struct Stage {
    int count = 7;
    std::size_t limit = 64;
    double scale = 1.5;
    bool enabled = true;
    std::string name = "min";
    Mode mode = Mode::Exact;
    Inner inner;
    int unkeyed = 3;  // no key: read() keeps the default
};

struct Tree {
    Stage stage;
    bool verbose = false;
};

const OptionKeys<Stage>& stage_keys() {
    static const auto keys =
        OptionKeys<Stage>()
            .number("stage.count", &Stage::count, 1, 10, "a count")
            .number("stage.limit", &Stage::limit, 0, 1000, "a limit")
            .number("stage.scale", &Stage::scale, 0.5, 2.0, "a scale")
            .flag("stage.enabled", &Stage::enabled, "on or off")
            .text("stage.name", &Stage::name, {"min", "max"}, "a name")
            .choice("stage.mode", &Stage::mode, {{"fast", Mode::Fast}, {"exact", Mode::Exact}}, "a mode")
            .number(
                "stage.ratio", [](auto& s) -> auto& { return s.inner.ratio; }, 0.0, 1.0, "nested");
    return keys;
}

}  // namespace

// The schema's defaults are the struct's own initial values, with the declared types and ranges.
TEST(OptionKeys, TheSchemaTakesTheStructsDefaults) {
    const ConfigSchema s = stage_keys().schema();
    ASSERT_EQ(s.params().size(), 7u);
    EXPECT_EQ(std::get<std::int64_t>(s.find("stage.count")->default_value), 7);
    EXPECT_EQ(std::get<std::int64_t>(s.find("stage.limit")->default_value), 64);
    EXPECT_EQ(std::get<double>(s.find("stage.scale")->default_value), 1.5);
    EXPECT_EQ(std::get<bool>(s.find("stage.enabled")->default_value), true);
    EXPECT_EQ(std::get<std::string>(s.find("stage.name")->default_value), "min");
    EXPECT_EQ(std::get<std::string>(s.find("stage.mode")->default_value), "exact");
    EXPECT_EQ(s.find("stage.mode")->choices, (std::vector<std::string>{"fast", "exact"}));
    EXPECT_EQ(std::get<double>(s.find("stage.ratio")->default_value), 0.25);
    EXPECT_EQ(*s.find("stage.count")->min, 1.0);
    EXPECT_EQ(*s.find("stage.count")->max, 10.0);
    EXPECT_EQ(s.find("stage.count")->allowed(), "integer in [1, 10]");
}

// A config read into the struct and written back gives the same values; fields without a key
// keep their defaults.
TEST(OptionKeys, ReadAndWriteRoundTrip) {
    const ConfigSchema s = stage_keys().schema();
    Config c(s);
    c.set("stage.count", std::int64_t{3});
    c.set("stage.scale", 0.75);
    c.set("stage.enabled", false);
    c.set("stage.name", std::string("max"));
    c.set("stage.mode", std::string("fast"));
    c.set("stage.ratio", 0.5);
    const Stage o = stage_keys().read(c);
    EXPECT_EQ(o.count, 3);
    EXPECT_EQ(o.limit, 64u);
    EXPECT_EQ(o.scale, 0.75);
    EXPECT_FALSE(o.enabled);
    EXPECT_EQ(o.name, "max");
    EXPECT_EQ(o.mode, Mode::Fast);
    EXPECT_EQ(o.inner.ratio, 0.5);
    EXPECT_EQ(o.unkeyed, 3);
    Config back(s);
    stage_keys().write(o, back);
    EXPECT_EQ(back.to_toml(), c.to_toml());
}

// validate() holds a struct set in code to the same ranges and choices a config is held to.
TEST(OptionKeys, ValidateUsesTheKeysRanges) {
    EXPECT_NO_THROW(stage_keys().validate(Stage{}));
    Stage s;
    s.count = 11;
    EXPECT_EQ(config_error([&] { stage_keys().validate(s); }), "stage.count = 11: must be integer in [1, 10]");
    s = {};
    s.scale = std::nan("");
    EXPECT_NE(config_error([&] { stage_keys().validate(s); }).find("stage.scale"), std::string::npos);
    s = {};
    s.inner.ratio = -0.1;
    EXPECT_EQ(config_error([&] { stage_keys().validate(s); }), "stage.ratio = -0.1: must be number in [0, 1]");
    s = {};
    s.name = "median";
    EXPECT_EQ(config_error([&] { stage_keys().validate(s); }), "stage.name = 'median': must be one of min, max");
}

// nest() gives a tree the keys of each member: one declaration serves the stage and the tree.
TEST(OptionKeys, NestedKeysReadIntoTheMember) {
    const auto tree = OptionKeys<Tree>().nest(&Tree::stage, stage_keys()).flag("verbose", &Tree::verbose, "talk");
    const ConfigSchema s = tree.schema();
    EXPECT_EQ(s.params().size(), 8u);
    Config c(s);
    c.set("stage.count", std::int64_t{9});
    c.set("verbose", true);
    const Tree t = tree.read(c);
    EXPECT_EQ(t.stage.count, 9);
    EXPECT_TRUE(t.verbose);
    Tree bad;
    bad.stage.limit = 1001;
    EXPECT_EQ(config_error([&] { tree.validate(bad); }), "stage.limit = 1001: must be integer in [0, 1000]");
}

// A key declared twice is a programming error, caught when the keys are built.
TEST(OptionKeys, DuplicateKeysAreAnError) {
    EXPECT_THROW(
        OptionKeys<Stage>().flag("stage.enabled", &Stage::enabled, "a").flag("stage.enabled", &Stage::enabled, "b"),
        std::logic_error);
}

// Merging two stages' schemas keeps a key both declare the same once (one concept, one
// default); the same name declared otherwise is a programming error.
TEST(OptionKeys, MergedSchemasShareAKeyOnlyWhenItIsTheSame) {
    const auto one = OptionKeys<Stage>().number("stage.count", &Stage::count, 1, 10, "a count").schema();
    const auto same = OptionKeys<Stage>()
                          .number("stage.count", &Stage::count, 1, 10, "a count")
                          .flag("stage.enabled", &Stage::enabled, "on or off")
                          .schema();
    ConfigSchema merged = one;
    merged.merge(same);
    ASSERT_EQ(merged.params().size(), 2u);
    EXPECT_EQ(merged.params()[0].key, "stage.count");
    EXPECT_EQ(merged.params()[1].key, "stage.enabled");
    const auto other_range = OptionKeys<Stage>().number("stage.count", &Stage::count, 1, 9, "a count").schema();
    ConfigSchema clash = one;
    EXPECT_THROW(clash.merge(other_range), std::logic_error);
    const auto other_default = OptionKeys<Stage>().number("stage.count", &Stage::limit, 1, 10, "a count").schema();
    ConfigSchema clash2 = one;
    EXPECT_THROW(clash2.merge(other_default), std::logic_error);
}
