#include "core/fill_holes.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <vector>

namespace skelseg {

namespace {

// The holes' steps: an edge used once (in either direction) is a boundary edge, and the hole
// runs against the face: face edge a→b on the boundary gives hole step b→a. The edges' uses are
// counted per lower vertex (each vertex's higher neighbours, sorted), in steps linear in the faces.
std::multimap<int, int> hole_steps(const TriangleSoup& soup) {
    auto for_each_edge = [&](auto&& f) {
        for (const auto& t : soup.triangles)
            for (std::size_t k = 0; k < 3; ++k)
                if (t[k] != t[(k + 1) % 3]) f(t[k], t[(k + 1) % 3]);
    };
    const std::size_t n = soup.points.size();
    std::vector<std::size_t> first(n + 1, 0);
    for_each_edge([&](int a, int b) { ++first[static_cast<std::size_t>(std::min(a, b)) + 1]; });
    for (std::size_t v = 0; v < n; ++v) first[v + 1] += first[v];
    std::vector<int> higher(first[n]);
    {
        std::vector<std::size_t> at(first.begin(), first.end() - 1);
        for_each_edge([&](int a, int b) { higher[at[static_cast<std::size_t>(std::min(a, b))]++] = std::max(a, b); });
    }
    for (std::size_t v = 0; v < n; ++v)
        std::sort(higher.begin() + static_cast<std::ptrdiff_t>(first[v]),
                  higher.begin() + static_cast<std::ptrdiff_t>(first[v + 1]));
    auto used_once = [&](int a, int b) {
        const auto lo = static_cast<std::size_t>(std::min(a, b));
        const auto begin = higher.begin() + static_cast<std::ptrdiff_t>(first[lo]),
                   end = higher.begin() + static_cast<std::ptrdiff_t>(first[lo + 1]);
        const auto [from, to] = std::equal_range(begin, end, std::max(a, b));
        return to - from == 1;
    };
    std::multimap<int, int> next;
    for_each_edge([&](int a, int b) {
        if (used_once(a, b)) next.emplace(b, a);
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

HoleFill hole_fill(const TriangleSoup& soup) {
    HoleFill fill;
    std::multimap<int, int> next = hole_steps(soup);
    while (!next.empty()) {
        const std::vector<int> loop = take_loop(next);
        if (loop.size() < 3) continue;
        Eigen::Vector3d c = Eigen::Vector3d::Zero();
        for (int v : loop) c += soup.points[static_cast<std::size_t>(v)];
        c /= static_cast<double>(loop.size());
        const auto centre = static_cast<int>(soup.points.size() + fill.points.size());
        fill.points.push_back(c);
        for (std::size_t i = 0; i < loop.size(); ++i)
            fill.triangles.push_back({loop[i], loop[(i + 1) % loop.size()], centre});
        ++fill.holes;
    }
    return fill;
}

TriangleSoup with_fill(const TriangleSoup& soup, const HoleFill& fill) {
    TriangleSoup out = soup;
    out.points.insert(out.points.end(), fill.points.begin(), fill.points.end());
    out.triangles.insert(out.triangles.end(), fill.triangles.begin(), fill.triangles.end());
    out.source_face.insert(out.source_face.end(), fill.triangles.size(), soup.faces_in_file);
    return out;
}

FilledSoup fill_holes(const TriangleSoup& soup) {
    const HoleFill fill = hole_fill(soup);
    return {with_fill(soup, fill), fill.holes, fill.triangles.size()};
}

}  // namespace skelseg
