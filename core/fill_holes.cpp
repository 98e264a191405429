#include "core/fill_holes.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <unordered_map>

namespace skelseg {

// NOLINTNEXTLINE(readability-function-cognitive-complexity)
FilledSoup fill_holes(const TriangleSoup& soup) {
    FilledSoup out;
    out.soup = soup;
    // Directed edges of all faces; an edge used once (in either direction) is a boundary edge.
    std::unordered_map<std::uint64_t, int> uses;
    auto key = [](int a, int b) {
        return (std::uint64_t{static_cast<std::uint32_t>(std::min(a, b))} << 32) |
               static_cast<std::uint32_t>(std::max(a, b));
    };
    for (const auto& t : soup.triangles)
        for (int k = 0; k < 3; ++k) {
            const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
            if (a != b) ++uses[key(a, b)];
        }
    // The hole runs against the face: face edge a→b on the boundary gives hole step b→a.
    std::multimap<int, int> next;
    for (const auto& t : soup.triangles)
        for (int k = 0; k < 3; ++k) {
            const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
            if (a != b && uses[key(a, b)] == 1) next.emplace(b, a);
        }
    while (!next.empty()) {
        std::vector<int> loop;
        auto it = next.begin();
        const int start = it->first;
        int cur = start;
        while (true) {
            auto step = next.find(cur);
            if (step == next.end()) break;  // an open chain (non-manifold boundary): give up on it
            loop.push_back(cur);
            cur = step->second;
            next.erase(step);
            if (cur == start) break;
        }
        if (cur != start || loop.size() < 3) continue;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int v : loop) c += soup.points[static_cast<std::size_t>(v)];
        c /= static_cast<double>(loop.size());
        const int centre = static_cast<int>(out.soup.points.size());
        out.soup.points.push_back(c);
        for (std::size_t i = 0; i < loop.size(); ++i) {
            out.soup.triangles.push_back({loop[i], loop[(i + 1) % loop.size()], centre});
            out.soup.source_face.push_back(out.soup.faces_in_file);
        }
        out.faces_added += loop.size();
        ++out.holes_filled;
    }
    return out;
}

}  // namespace skelseg
