#include "graphcut/binary_cut.hpp"
#include "pipeline/segment.hpp"
#include "runners/http.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <set>
#include <string>

using namespace skelseg;

// A request to `skelseg serve` may set every key but the machine's: a free-text key can name a
// path, so each must be a machine key; and the bounds the server keeps are machine keys.
TEST(ServeKeys, EveryFreeTextKeyAndEveryBoundIsAMachineKey) {
    ConfigSchema all = segment_schema();
    all.merge(cut_schema());
    std::set<std::string> machine;
    for (const ParamSpec& p : all.params()) {
        if (std::holds_alternative<std::string>(p.default_value) && p.choices.empty()) {
            EXPECT_TRUE(p.machine) << p.key << " is free text (a path?) but not a machine key";
        }
        if (p.machine) machine.insert(p.key);
    }
    for (const char* key : {"cache.dir", "cache.max_mb", "voxel.max_resolution", "field.max_memory_gb"})
        EXPECT_EQ(machine.count(key), 1u) << key;
    // The method's own keys stay settable.
    for (const char* key : {"voxel.resolution", "salience.min_area", "segment.parts", "cut.weight"})
        EXPECT_EQ(machine.count(key), 0u) << key;
}

TEST(Http, PercentEncodingKeepsOnlyTheUnreservedBytes) {
    EXPECT_EQ(http::percent_encode("aZ09-._~"), "aZ09-._~");
    EXPECT_EQ(http::percent_encode("a b/?#&=%+\xff"), "a%20b%2F%3F%23%26%3D%25%2B%FF");
}

TEST(Http, AnErrorIsOneLineOfValidJsonWhateverItsBytes) {
    const http::Response r = http::error(400, "bad \xff\xfe bytes\nand a second line");
    EXPECT_EQ(r.status, 400);
    const nlohmann::json j = nlohmann::json::parse(*r.body);  // throws on invalid UTF-8
    ASSERT_TRUE(j.contains("error"));
    const std::string line = j["error"];
    EXPECT_EQ(line.find('\n'), std::string::npos);
    EXPECT_EQ(line.find("second"), std::string::npos);
    EXPECT_NE(line.find("bad"), std::string::npos);
}
