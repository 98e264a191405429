#include "core/config.hpp"
#include "core/errors.hpp"
#include "core/options.hpp"
#include "test_support.hpp"

#include <nlohmann/json.hpp>

using namespace skelseg;
using skelseg::test::config_error;
using skelseg::test::TempDir;
using skelseg::test::write_file;

namespace {

// A stage's options, one of each kind of key.
struct Stage {
    int resolution = 96;
    double order = 6.0;
    bool exact = true;
    std::string method = "fft";
    int seed = 0;
};

ConfigSchema schema() {
    return OptionKeys<Stage>()
        .number("voxel.resolution", &Stage::resolution, 16, 1024, "voxels along the longest side")
        .number("field.order", &Stage::order, 1.0, 12.0, "exponent m")
        .flag("field.exact", &Stage::exact, "full sum")
        .text("field.method", &Stage::method, {"direct", "fft"}, "method")
        .number("seed", &Stage::seed, 0, 100, "seed")
        .schema();
}

}  // namespace

TEST(Config, DefaultsThenFileThenOverrides) {
    TempDir dir;
    write_file(dir / "c.toml", "seed = 7\n[voxel]\nresolution = 128\n[field]\norder = 4\nmethod = \"direct\"\n");
    const auto s = schema();
    const Config c = resolve_config(s, dir / "c.toml", {"voxel.resolution=64", "field.exact=false"});
    EXPECT_EQ(c.get_int("voxel.resolution"), 64);
    EXPECT_EQ(c.get_double("field.order"), 4.0);  // a TOML integer is fine for a real key
    EXPECT_FALSE(c.get_bool("field.exact"));
    EXPECT_EQ(c.get_string("field.method"), "direct");
    EXPECT_EQ(c.get_int("seed"), 7);
}

TEST(Config, ResolvedTomlReadsBackToTheSameValues) {
    TempDir dir;
    const auto s = schema();
    const Config c = resolve_config(s, std::nullopt, {"field.order=7.25", "field.method=direct", "seed=3"});
    write_config(dir / "resolved.toml", c, "test");
    const Config back = resolve_config(s, dir / "resolved.toml", {});
    EXPECT_EQ(back.to_json(), c.to_json());
    EXPECT_EQ(back.get_double("field.order"), 7.25);
}

TEST(Config, UnknownKeyIsAnErrorNamingIt) {
    const auto s = schema();
    const auto msg = config_error([&] { resolve_config(s, std::nullopt, {"voxel.resoluton=64"}); });
    EXPECT_NE(msg.find("unknown config key 'voxel.resoluton'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("voxel.resolution"), std::string::npos) << "lists the known keys: " << msg;

    TempDir dir;
    write_file(dir / "c.toml", "[voxel]\nresolutoin = 3\n");
    const auto from_file = config_error([&] { resolve_config(s, dir / "c.toml", {}); });
    EXPECT_NE(from_file.find("c.toml:2"), std::string::npos) << from_file;
    EXPECT_NE(from_file.find("'voxel.resolutoin'"), std::string::npos) << from_file;
}

TEST(Config, OutOfRangeIsAnErrorNamingKeyAndRange) {
    const auto s = schema();
    const auto msg = config_error([&] { resolve_config(s, std::nullopt, {"voxel.resolution=5000"}); });
    EXPECT_NE(msg.find("'voxel.resolution' = 5000 is out of range: must be integer in [16, 1024]"), std::string::npos)
        << msg;
    const auto choice = config_error([&] { resolve_config(s, std::nullopt, {"field.method=magic"}); });
    EXPECT_NE(choice.find("must be one of direct, fft"), std::string::npos) << choice;
    const auto nan = config_error([&] { resolve_config(s, std::nullopt, {"field.order=nan"}); });
    EXPECT_NE(nan.find("out of range"), std::string::npos) << nan;
}

TEST(Config, WrongTypeAndMalformedOverrides) {
    const auto s = schema();
    EXPECT_NE(config_error([&] { resolve_config(s, std::nullopt, {"voxel.resolution=6.5"}); }).find("must be integer"),
              std::string::npos);
    EXPECT_NE(config_error([&] { resolve_config(s, std::nullopt, {"field.exact=maybe"}); }).find("must be boolean"),
              std::string::npos);
    EXPECT_NE(config_error([&] { resolve_config(s, std::nullopt, {"novalue"}); }).find("not of the form key=value"),
              std::string::npos);
    TempDir dir;
    write_file(dir / "c.toml", "[voxel]\nresolution = \"high\"\n");
    EXPECT_NE(config_error([&] { resolve_config(s, dir / "c.toml", {}); }).find("must be integer"), std::string::npos);
}

TEST(Config, TomlSyntaxErrorNamesFileAndLine) {
    TempDir dir;
    write_file(dir / "bad.toml", "seed = 1\n[voxel\n");
    const auto s = schema();
    const auto msg = config_error([&] { resolve_config(s, dir / "bad.toml", {}); });
    EXPECT_NE(msg.find("bad.toml:2: TOML syntax error"), std::string::npos) << msg;
}

TEST(Config, MissingConfigFileIsAFileError) {
    const auto s = schema();
    EXPECT_THROW(resolve_config(s, std::filesystem::path("/nonexistent.toml"), {}), FileError);
}
