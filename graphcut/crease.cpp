#include "graphcut/crease.hpp"

#include "core/config.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <map>
#include <numeric>
#include <set>
#include <utility>

namespace skelseg {
namespace {

void relabel(Labels& labels, int from, int to) {
    for (auto& l : labels)
        if (l == from) l = to;
}

}  // namespace

namespace {

using Shared = std::map<std::pair<int, int>, std::pair<double, double>>;

// Side i of face f (face f·3 + i) where it is the lower face of an edge between two labels: the
// edge's κ-weighted and plain lengths added to the pair's sums; false where it is not.
bool add_boundary_side(const BoundaryMesh& bm, const Labels& labels, std::size_t side, Shared& shared) {
    const std::size_t f = side / 3, i = side % 3;
    const int g = bm.face_across[f][i];
    if (g < 0 || static_cast<std::size_t>(g) < f) return false;
    const int a = labels[f], b = labels[static_cast<std::size_t>(g)];
    if (a == b) return false;
    const auto e = static_cast<std::size_t>(bm.face_edges[f][i]);
    const auto& ev = bm.edge_vertices[e];
    const double kappa = 0.5 * (bm.kappa[static_cast<std::size_t>(ev[0])] + bm.kappa[static_cast<std::size_t>(ev[1])]);
    auto& acc = shared[{std::min(a, b), std::max(a, b)}];
    acc.first += kappa * bm.edge_length[e];
    acc.second += bm.edge_length[e];
    return true;
}

}  // namespace

std::map<std::pair<int, int>, std::pair<double, double>> label_boundaries(const BoundaryMesh& bm,
                                                                          const Labels& labels) {
    Shared shared;
    for (std::size_t side = 0; side < 3 * bm.face_across.size(); ++side) add_boundary_side(bm, labels, side, shared);
    return shared;
}

void CreaseOptions::validate() const {
    check_range("crease threshold", threshold, -100.0, 100.0);
    check_range("crease min_area", min_area, 0.0, 0.5);
    check_range("crease max_strength", max_strength, -100.0, 100.0);
    check_range("crease min_protrusion", min_protrusion, 0.0, 100.0);
}

namespace {

// The regions of crease_parts as they are grown and merged.
class CreaseRegions {
public:
    CreaseRegions(const BoundaryMesh& bm, const CreaseOptions& o, const Labels* within)
        : bm_(bm), o_(o), within_(within), n_(bm.face_vertices.size()), crease_(n_, 0), labels_(n_, -1) {}

    //! Faces whose mean vertex curvature is below the threshold; how many. The three values are
    //! summed in increasing order, not in the order the file wrote the corners.
    std::size_t mark_creases() {
        std::size_t count = 0;
        for (std::size_t f = 0; f < n_; ++f) {
            std::array<double, 3> k{};
            for (std::size_t c = 0; c < 3; ++c) k[c] = bm_.kappa[static_cast<std::size_t>(bm_.face_vertices[f][c])];
            std::sort(k.begin(), k.end());
            crease_[f] = (k[0] + k[1] + k[2]) / 3.0 < o_.threshold;
            count += crease_[f];
        }
        return count;
    }

    //! Regions: edge-connected non-crease faces, numbered by their lowest vertex in position
    //! order (x, then y, then z), so that the merges' ties do not follow the file's order; how many.
    int grow_regions() {
        for (std::size_t s = 0; s < n_; ++s)
            if (!crease_[s] && labels_[s] < 0) flood(s, false, nullptr);
        number_by_position();
        return regions_;
    }

    //! Crease faces join the region that reaches them first, breadth first from all regions a
    //! step at a time; a face reached by several at once joins the lowest-numbered (by position).
    //! A crease-only piece of the surface: region 0; of a part (within): a region of its own.
    void assign_creases() {
        std::vector<std::size_t> frontier;
        for (std::size_t f = 0; f < n_; ++f)
            if (labels_[f] >= 0) frontier.push_back(f);
        std::vector<int> reached(n_, -1);
        while (!frontier.empty()) frontier = step(frontier, reached);
        for (std::size_t s = 0; s < n_; ++s) {
            if (labels_[s] >= 0) continue;
            if (within_)
                flood(s, true, nullptr);
            else
                labels_[s] = 0;
        }
        // Each region's part of `within` (regions never span two).
        part_of_.assign(static_cast<std::size_t>(regions_), 0);
        if (within_)
            for (std::size_t f = 0; f < n_; ++f) part_of_[static_cast<std::size_t>(labels_[f])] = (*within_)[f];
    }

    //! Small regions into the neighbour they share most boundary with, the smallest first.
    void merge_small() {
        const double min_area = o_.min_area * bm_.total_area;
        std::set<int> stuck;
        for (;;) {
            std::vector<double> area;
            std::vector<std::uint8_t> present;
            region_areas(area, present);
            if (std::count(present.begin(), present.end(), std::uint8_t{1}) < 2) break;
            int smallest = -1;
            for (std::size_t l = 0; l < area.size(); ++l) {
                if (!present[l]) continue;
                const double a = area[l];
                if (a < min_area && !stuck.count(static_cast<int>(l)) &&
                    (smallest < 0 || a < area[static_cast<std::size_t>(smallest)]))
                    smallest = static_cast<int>(l);
            }
            if (smallest < 0) break;
            const int into = longest_neighbour(shared_boundaries(), smallest);
            if (into >= 0) {
                relabel(labels_, smallest, into);
                continue;
            }
            // A small piece touching nothing (of its part): left as it is.
            if (!within_) break;
            stuck.insert(smallest);
        }
    }

    //! Inside given parts, regions that do not protrude go into the neighbour of their part they
    //! share most boundary with, the flattest first. A region's protrusion is measured by its
    //! normals, not by its boundary (a crease region's boundary zigzags along mesh edges, up to
    //! half as long again as the crease): with c = |Σ area·normal| / Σ area, 1 / (4π c) is
    //! area / boundary length² exactly for a spherical cap (c = (1 + cos θ) / 2) and gives the
    //! isoperimetric bound 1/(4π) for a flat region (c = 1); a limb's tube has c near 0.
    void merge_flat() {
        const std::vector<Eigen::Vector3d> normal = area_normals();
        for (;;) {
            const auto shared = shared_boundaries();
            const int flattest = flattest_region(normal, shared);
            if (flattest < 0) break;
            relabel(labels_, flattest, longest_neighbour(shared, flattest));
        }
    }

    //! Weak boundaries merged, the weakest first.
    void merge_weak() {
        for (;;) {
            const auto shared = shared_boundaries();
            auto weakest = shared.end();
            auto strength = [](const auto& it) { return it->second.first / it->second.second; };
            for (auto it = shared.begin(); it != shared.end(); ++it)
                if (mergeable(it->first) && strength(it) > o_.max_strength &&
                    (weakest == shared.end() || strength(it) > strength(weakest)))
                    weakest = it;
            if (weakest == shared.end()) break;
            relabel(labels_, weakest->first.second, weakest->first.first);
        }
    }

    const Labels& labels() const { return labels_; }

private:
    // label_boundaries of the current labels. Regions only merge, so the sides between two labels
    // are found once (at the first call, once every face has a region) and only those read again:
    // the same sums in the same order, without a pass over the whole mesh per merge.
    Shared shared_boundaries() {
        Shared shared;
        if (!sides_found_) {
            for (std::size_t side = 0; side < 3 * n_; ++side)
                if (add_boundary_side(bm_, labels_, side, shared)) sides_.push_back(side);
            sides_found_ = true;
            return shared;
        }
        for (const std::size_t side : sides_) add_boundary_side(bm_, labels_, side, shared);
        return shared;
    }

    // Per region, its area (summed in face order) and whether any face has it.
    void region_areas(std::vector<double>& area, std::vector<std::uint8_t>& present) const {
        area.assign(static_cast<std::size_t>(regions_), 0.0);
        present.assign(static_cast<std::size_t>(regions_), 0);
        for (std::size_t f = 0; f < n_; ++f) {
            const auto l = static_cast<std::size_t>(labels_[f]);
            area[l] += bm_.face_area[f];
            present[l] = 1;
        }
    }

    // One breadth-first step from `frontier`: each unlabelled face next to it (in its part) takes
    // the lowest label among its frontier neighbours; returns those faces.
    std::vector<std::size_t> step(const std::vector<std::size_t>& frontier, std::vector<int>& reached) {
        std::vector<std::size_t> next;
        for (const std::size_t f : frontier)
            for (const int g : bm_.face_across[f]) {
                const auto h = static_cast<std::size_t>(g);
                if (g < 0 || labels_[h] >= 0 || !same_part(f, h)) continue;
                if (reached[h] < 0) next.push_back(h);
                if (reached[h] < 0 || labels_[f] < reached[h]) reached[h] = labels_[f];
            }
        for (const std::size_t h : next) labels_[h] = reached[h];
        return next;
    }

    // Renumbers the regions by their lowest vertex in position order.
    void number_by_position() {
        using Point = std::array<double, 3>;
        std::vector<Point> lowest(static_cast<std::size_t>(regions_), Point{HUGE_VAL, HUGE_VAL, HUGE_VAL});
        for (std::size_t f = 0; f < n_; ++f) {
            if (labels_[f] < 0) continue;
            Point& low = lowest[static_cast<std::size_t>(labels_[f])];
            for (const int v : bm_.face_vertices[f]) {
                const auto& q = bm_.mesh->point(bm_.mesh->vertex_handle(static_cast<unsigned>(v)));
                low = std::min(low, Point{q[0], q[1], q[2]});
            }
        }
        std::vector<int> order(static_cast<std::size_t>(regions_));
        std::iota(order.begin(), order.end(), 0);
        std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
            return lowest[static_cast<std::size_t>(a)] < lowest[static_cast<std::size_t>(b)];
        });
        std::vector<int> number(order.size());
        for (std::size_t i = 0; i < order.size(); ++i) number[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
        for (int& l : labels_)
            if (l >= 0) l = number[static_cast<std::size_t>(l)];
    }

    // Two faces may share a region only inside one part of `within`.
    bool same_part(std::size_t f, std::size_t g) const { return !within_ || (*within_)[f] == (*within_)[g]; }
    bool mergeable(const std::pair<int, int>& pair) const {
        return part_of_[static_cast<std::size_t>(pair.first)] == part_of_[static_cast<std::size_t>(pair.second)];
    }

    // One region from face s: the unlabelled faces it reaches across edges, within its part,
    // through non-crease faces only (or through any, for a crease-only piece); each face reached
    // goes into `reached` when given.
    void flood(std::size_t s, bool through_creases, std::deque<std::size_t>* reached) {
        labels_[s] = regions_;
        std::deque<std::size_t> q{s};
        while (!q.empty()) {
            const std::size_t f = q.front();
            q.pop_front();
            if (reached) reached->push_back(f);
            for (const int g : bm_.face_across[f]) {
                if (g < 0) continue;
                const auto h = static_cast<std::size_t>(g);
                if (labels_[h] < 0 && (through_creases || !crease_[h]) && same_part(f, h))
                    labels_[h] = regions_, q.push_back(h);
            }
        }
        ++regions_;
    }

    // The mergeable neighbour of region l with the longest shared boundary, or −1.
    int longest_neighbour(const Shared& shared, int l) const {
        int into = -1;
        double longest = 0.0;
        for (const auto& [pair, acc] : shared) {
            if ((pair.first != l && pair.second != l) || !mergeable(pair)) continue;
            if (acc.second > longest) longest = acc.second, into = pair.first == l ? pair.second : pair.first;
        }
        return into;
    }

    std::vector<Eigen::Vector3d> area_normals() const {
        std::vector<Eigen::Vector3d> normal(n_);
        auto point = [&](int v) {
            const auto& q = bm_.mesh->point(bm_.mesh->vertex_handle(static_cast<unsigned>(v)));
            return Eigen::Vector3d(q[0], q[1], q[2]);
        };
        for (std::size_t f = 0; f < n_; ++f) {
            // From the corner lowest in position order (the orientation kept), not the file's first.
            std::array<Eigen::Vector3d, 3> c = {point(bm_.face_vertices[f][0]), point(bm_.face_vertices[f][1]),
                                                point(bm_.face_vertices[f][2])};
            const auto lowest = std::min_element(c.begin(), c.end(), [](const auto& a, const auto& b) {
                return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
            });
            std::rotate(c.begin(), lowest, c.end());
            normal[f] = 0.5 * (c[1] - c[0]).cross(c[2] - c[0]);
        }
        return normal;
    }

    // Of the regions with a neighbour in their own part, the one protruding least, below
    // min_protrusion; −1 when none.
    int flattest_region(const std::vector<Eigen::Vector3d>& normal, const Shared& shared) const {
        std::vector<Eigen::Vector3d> sum(static_cast<std::size_t>(regions_), Eigen::Vector3d::Zero());
        std::vector<double> area;
        std::vector<std::uint8_t> present;
        region_areas(area, present);
        for (std::size_t f = 0; f < n_; ++f) sum[static_cast<std::size_t>(labels_[f])] += normal[f];
        std::set<int> divided;
        for (const auto& [pair, acc] : shared)
            if (mergeable(pair)) divided.insert(pair.first), divided.insert(pair.second);
        int flattest = -1;
        double lowest = o_.min_protrusion;
        for (const int l : divided) {
            const auto r = static_cast<std::size_t>(l);
            const double c = area[r] > 0.0 ? sum[r].norm() / area[r] : 0.0;
            const double p = c > 0.0 ? 1.0 / (4.0 * M_PI * c) : 1e300;
            if (p < lowest) lowest = p, flattest = l;
        }
        return flattest;
    }

    const BoundaryMesh& bm_;
    const CreaseOptions& o_;
    const Labels* within_;
    std::size_t n_;
    std::vector<std::uint8_t> crease_;
    Labels labels_;
    int regions_ = 0;
    std::vector<int> part_of_;
    std::vector<std::size_t> sides_;  // shared_boundaries: the face sides between two regions
    bool sides_found_ = false;
};

}  // namespace

CreaseResult crease_parts(const BoundaryMesh& bm, const CreaseOptions& o, const Labels* within) {
    o.validate();
    CreaseResult out;
    out.labels.assign(bm.face_vertices.size(), 0);
    if (bm.face_vertices.empty()) return out;
    CreaseRegions r(bm, o, within);
    out.crease_faces = r.mark_creases();
    out.regions = static_cast<std::size_t>(r.grow_regions());
    if (within) {  // nothing divides a part: the parts as they were
        out.labels = compact_labels(*within);
        out.parts = count_labels(out.labels);
    }
    if (out.regions < 2) return out;
    r.assign_creases();
    r.merge_small();
    if (within && o.min_protrusion > 0.0) r.merge_flat();
    r.merge_weak();
    out.labels = compact_labels(r.labels());
    out.parts = count_labels(out.labels);
    return out;
}

}  // namespace skelseg
