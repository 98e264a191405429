#include "core/labels.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <unordered_map>

namespace skelseg {
namespace fs = std::filesystem;

void write_seg(const fs::path& path, const Labels& labels) {
    std::string text;
    text.reserve(labels.size() * 3);
    for (int l : labels) {
        text += std::to_string(l);
        text += '\n';
    }
    write_text_atomically(path, text);
}

Labels read_seg(const fs::path& path, std::optional<std::size_t> expected_faces) {
    std::ifstream in(path);
    if (!in) throw FileError(fmt::format("cannot open segmentation file '{}'", path.string()));
    Labels labels;
    std::string line;
    std::size_t number = 0;
    while (std::getline(in, line)) {
        ++number;
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos) continue;
        const auto last = line.find_last_not_of(" \t\r");
        int value = 0;
        const char* b = line.data() + first;
        const char* e = line.data() + last + 1;
        auto [ptr, ec] = std::from_chars(b, e, value);
        if (ec != std::errc() || ptr != e)
            throw InputError(fmt::format("{}:{}: '{}' is not an integer label", path.string(), number,
                                         line.substr(first, last - first + 1)));
        labels.push_back(value);
    }
    if (expected_faces && labels.size() != *expected_faces)
        throw InputError(
            fmt::format("{} has {} labels but the mesh has {} faces", path.string(), labels.size(), *expected_faces));
    return labels;
}

Labels compact_labels(const Labels& labels) {
    std::unordered_map<int, int> map;
    Labels out;
    out.reserve(labels.size());
    for (int l : labels) out.push_back(map.try_emplace(l, static_cast<int>(map.size())).first->second);
    return out;
}

std::size_t count_labels(const Labels& labels) {
    return std::set<int>(labels.begin(), labels.end()).size();
}

std::array<unsigned char, 3> label_colour(int label) {
    // The first twelve are a qualitative palette (ColorBrewer "Paired"-like, reordered so that
    // neighbours differ); beyond it, hues step by the golden angle.
    static constexpr std::array<std::array<unsigned char, 3>, 12> kPalette = {{{31, 120, 180},
                                                                               {227, 26, 28},
                                                                               {51, 160, 44},
                                                                               {255, 127, 0},
                                                                               {106, 61, 154},
                                                                               {177, 89, 40},
                                                                               {166, 206, 227},
                                                                               {251, 154, 153},
                                                                               {178, 223, 138},
                                                                               {253, 191, 111},
                                                                               {202, 178, 214},
                                                                               {255, 255, 153}}};
    if (label >= 0 && label < static_cast<int>(kPalette.size())) return kPalette[static_cast<std::size_t>(label)];
    if (label < 0) return {128, 128, 128};
    const double h = std::fmod(static_cast<double>(label) * 137.50776405, 360.0) / 60.0;
    const double s = 0.65, v = 0.9;
    const double c = v * s, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1)), m = v - c;
    double r = 0, g = 0, b = 0;
    switch (static_cast<int>(h)) {
        case 0:
            r = c;
            g = x;
            break;
        case 1:
            r = x;
            g = c;
            break;
        case 2:
            g = c;
            b = x;
            break;
        case 3:
            g = x;
            b = c;
            break;
        case 4:
            r = x;
            b = c;
            break;
        default:
            r = c;
            b = x;
            break;
    }
    auto byte = [&](double u) { return static_cast<unsigned char>(std::lround((u + m) * 255.0)); };
    return {byte(r), byte(g), byte(b)};
}

std::vector<std::array<unsigned char, 3>> label_colours(const Labels& labels) {
    std::vector<std::array<unsigned char, 3>> out;
    out.reserve(labels.size());
    for (int l : labels) out.push_back(label_colour(l));
    return out;
}

}  // namespace skelseg
