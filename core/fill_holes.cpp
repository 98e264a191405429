#include "core/fill_holes.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <unordered_map>

namespace skelseg {

namespace {

std::uint64_t edge_key(int a, int b) {
    return (std::uint64_t{static_cast<std::uint32_t>(std::min(a, b))} << 32) |
           static_cast<std::uint32_t>(std::max(a, b));
}

// The holes' steps: an edge used once (in either direction) is a boundary edge, and the hole
// runs against the face: face edge a→b on the boundary gives hole step b→a.
std::multimap<int, int> hole_steps(const TriangleSoup& soup) {
    std::unordered_map<std::uint64_t, int> uses;
    auto for_each_edge = [&](auto&& f) {
        for (const auto& t : soup.triangles)
            for (std::size_t k = 0; k < 3; ++k)
                if (t[k] != t[(k + 1) % 3]) f(t[k], t[(k + 1) % 3]);
    };
    for_each_edge([&](int a, int b) { ++uses[edge_key(a, b)]; });
    std::multimap<int, int> next;
    for_each_edge([&](int a, int b) {
        if (uses[edge_key(a, b)] == 1) next.emplace(b, a);
    });
    return next;
}

// Follows steps from the first remaining one, consuming them; the loop's vertices, or empty
// when the chain does not close (a non-manifold boundary: given up on).
std::vector<int> take_loop(std::multimap<int, int>& next) {
    std::vector<int> loop;
    const int start = next.begin()->first;
    int cur = start;
    while (true) {
        auto step = next.find(cur);
        if (step == next.end()) return {};
        loop.push_back(cur);
        cur = step->second;
        next.erase(step);
        if (cur == start) return loop;
    }
}

}  // namespace

FilledSoup fill_holes(const TriangleSoup& soup) {
    FilledSoup out;
    out.soup = soup;
    std::multimap<int, int> next = hole_steps(soup);
    while (!next.empty()) {
        const std::vector<int> loop = take_loop(next);
        if (loop.size() < 3) continue;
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
