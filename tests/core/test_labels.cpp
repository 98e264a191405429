#include "core/errors.hpp"
#include "core/labels.hpp"
#include "test_support.hpp"

#include <set>

using namespace skelseg;
using skelseg::test::TempDir;

TEST(Labels, SegRoundTrip) {
    TempDir dir;
    const Labels labels = {3, 3, 0, 7, -1, 2};
    write_seg(dir / "a.seg", labels);
    EXPECT_EQ(skelseg::test::read_file(dir / "a.seg"), "3\n3\n0\n7\n-1\n2\n");
    EXPECT_EQ(read_seg(dir / "a.seg", labels.size()), labels);
}

TEST(Labels, LineCountMismatchIsAnError) {
    TempDir dir;
    write_seg(dir / "a.seg", {1, 2, 3});
    try {
        read_seg(dir / "a.seg", 4);
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("has 3 labels but the mesh has 4 faces"), std::string::npos) << e.what();
    }
}

TEST(Labels, NonIntegerLineIsAnError) {
    TempDir dir;
    skelseg::test::write_file(dir / "a.seg", "1\n2.5\n");
    EXPECT_THROW(read_seg(dir / "a.seg"), InputError);
    EXPECT_THROW(read_seg(dir / "missing.seg"), FileError);
}

TEST(Labels, CompactKeepsFirstAppearanceOrder) {
    EXPECT_EQ(compact_labels({10, 10, 4, 10, 99, 4}), (Labels{0, 0, 1, 0, 2, 1}));
    EXPECT_EQ(count_labels({5, 1, 5, 2}), 3u);
}

TEST(Labels, ColoursAreDistinctAndStable) {
    std::set<std::array<unsigned char, 3>> seen;
    for (int l = 0; l < 40; ++l) seen.insert(label_colour(l));
    EXPECT_EQ(seen.size(), 40u);
    // The colours files and figures carry (experiments/figures/figlib.py mirrors them): the
    // palette's first and last, then the golden-angle hues.
    EXPECT_EQ(label_colour(0), (std::array<unsigned char, 3>{31, 120, 180}));
    EXPECT_EQ(label_colour(11), (std::array<unsigned char, 3>{255, 255, 153}));
}
