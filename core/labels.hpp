#pragma once
//! Per-face part labels: `.seg` files and the part colour map.

#include <array>
#include <filesystem>
#include <optional>
#include <vector>

namespace skelseg {

//! One label per face, mesh face order (= input file order).
using Labels = std::vector<int>;

//! Writes one integer per face per line, atomically.
void write_seg(const std::filesystem::path& path, const Labels& labels);

//! Reads a `.seg` file. With `expected_faces`, a line count that differs is an error naming
//! both counts.
Labels read_seg(const std::filesystem::path& path, std::optional<std::size_t> expected_faces = std::nullopt);

//! Relabels to 0..k-1 in order of first appearance (benchmark labels are arbitrary integers).
Labels compact_labels(const Labels& labels);

//! Number of distinct labels.
std::size_t count_labels(const Labels& labels);

//! The part colour map: distinct, well-separated colours, the same for a label everywhere.
std::array<unsigned char, 3> label_colour(int label);

//! One colour per face.
std::vector<std::array<unsigned char, 3>> label_colours(const Labels& labels);

}  // namespace skelseg
