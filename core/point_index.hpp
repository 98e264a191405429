#pragma once
//! The project's one spatial index over 3-D points (see PointIndex).

#include <tbb/parallel_invoke.h>
#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

namespace skelseg {

//! 3-D points with ids: the nearest point, every point within a radius, or whether one within
//! it passes a test. Points given at once are one k-d tree (median splits along the longest side
//! of each range's box); points added one at a time join a short unsorted run, and a full run
//! merges with the trees of its size into one tree twice as large (the logarithmic method), so a
//! query between additions searches a run and about log n trees. Every answer is the same
//! whatever the order the trees visit points in: the nearest of several as near is the lowest
//! id; visits are for the caller to combine order-independently. The trees are the same at any
//! thread count. Queries may run on several threads at once; additions may not.
template <class Id = int>
class PointIndex {
public:
    //! An empty index.
    PointIndex() = default;

    //! Points with ids 0, 1, … in their order, as one tree (built on the threads when large).
    explicit PointIndex(const std::vector<Eigen::Vector3d>& points) {
        std::vector<Entry> entries(points.size());
        for (std::size_t i = 0; i < points.size(); ++i) entries[i] = {points[i], static_cast<Id>(i), 0};
        // In the slot of the smallest merged size that holds them, so later runs merge into it.
        std::size_t slot = 0;
        while (kRun << slot < points.size()) ++slot;
        trees_.resize(slot + 1);
        trees_[slot] = Tree(std::move(entries));
    }

    //! Adds a point.
    void add(const Eigen::Vector3d& p, Id id) {
        run_.push_back({p, id, 0});
        if (run_.size() < kRun) return;
        // The run and every tree of its size and the next sizes up, while there are such, into one.
        std::vector<Entry> merged = std::move(run_);
        run_.clear();
        std::size_t slot = 0;
        for (; slot < trees_.size() && !trees_[slot].entries.empty(); ++slot) {
            const std::vector<Entry>& e = trees_[slot].entries;
            merged.insert(merged.end(), e.begin(), e.end());
            trees_[slot] = Tree();
        }
        if (slot == trees_.size()) trees_.emplace_back();
        trees_[slot] = Tree(std::move(merged));
    }

    //! The number of points.
    std::size_t size() const {
        std::size_t n = run_.size();
        for (const Tree& t : trees_) n += t.entries.size();
        return n;
    }

    //! The id of the point nearest p by (p − q).squaredNorm(); of several as near, the lowest;
    //! none when the index is empty.
    std::optional<Id> nearest(const Eigen::Vector3d& p) const {
        Best best;
        for (const Entry& e : run_) best.consider(e, p);
        for (const Tree& t : trees_) t.nearest(0, t.entries.size(), p, best);
        if (!best.found) return std::nullopt;
        return best.id;
    }

    //! Calls visit(id, q) for every point q within r of p (|q − p| ≤ r), in no set order.
    template <class Visit>
    void for_each_within(const Eigen::Vector3d& p, double r, Visit&& visit) const {
        any_within(p, r, [&](Id id, const Eigen::Vector3d& q) {
            visit(id, q);
            return false;
        });
    }

    //! Whether test(id, q) holds for some point q within r of p; stops at the first that does.
    template <class Test>
    bool any_within(const Eigen::Vector3d& p, double r, Test&& test) const {
        const double r2 = r * r;
        for (const Entry& e : run_)
            if ((e.p - p).squaredNorm() <= r2 && test(e.id, e.p)) return true;
        for (const Tree& t : trees_)
            if (t.any_within(0, t.entries.size(), p, r2, test)) return true;
        return false;
    }

private:
    // Points added one at a time wait in a run this long before they become a tree.
    static constexpr std::size_t kRun = 32;
    // Ranges this small are scanned, not split.
    static constexpr std::size_t kLeaf = 8;
    // Ranges this large build their halves on two threads.
    static constexpr std::size_t kParallel = std::size_t{1} << 15;

    struct Entry {
        Eigen::Vector3d p;
        Id id{};
        std::uint8_t axis = 0;  // where the entry splits a range: its axis
    };

    struct Best {
        bool found = false;
        Id id{};
        double d = 0.0;
        void consider(const Entry& e, const Eigen::Vector3d& p) {
            const double de = (e.p - p).squaredNorm();
            if (!found || de < d || (de == d && e.id < id)) {
                found = true;
                id = e.id;
                d = de;
            }
        }
    };

    // Entries in tree order: in a range [lo, hi) the entry at mid = (lo + hi) / 2 splits it along
    // its axis at its own coordinate, those before mid no greater there, those after no smaller.
    struct Tree {
        std::vector<Entry> entries;

        Tree() = default;
        explicit Tree(std::vector<Entry> e) : entries(std::move(e)) {
            Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
            Eigen::Vector3d hi = Eigen::Vector3d::Constant(std::numeric_limits<double>::lowest());
            for (const Entry& x : entries) {
                lo = lo.cwiseMin(x.p);
                hi = hi.cwiseMax(x.p);
            }
            build(0, entries.size(), lo, hi);
        }

        // Splits along the longest side of the range's box at the median (ties in order of id),
        // the box's halves passed down; the halves are disjoint ranges, so building them on two
        // threads gives the same tree.
        void build(std::size_t lo, std::size_t hi, Eigen::Vector3d box_lo, Eigen::Vector3d box_hi) {
            if (hi - lo <= kLeaf) return;
            Eigen::Index axis = 0;
            (box_hi - box_lo).maxCoeff(&axis);
            const std::size_t mid = (lo + hi) / 2;
            const auto first = entries.begin();
            std::nth_element(first + static_cast<std::ptrdiff_t>(lo), first + static_cast<std::ptrdiff_t>(mid),
                             first + static_cast<std::ptrdiff_t>(hi), [axis](const Entry& a, const Entry& b) {
                                 return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.id < b.id);
                             });
            entries[mid].axis = static_cast<std::uint8_t>(axis);
            const double split = entries[mid].p[axis];
            Eigen::Vector3d left_hi = box_hi, right_lo = box_lo;
            left_hi[axis] = split;
            right_lo[axis] = split;
            if (hi - lo >= kParallel) {
                tbb::parallel_invoke([&] { build(lo, mid, box_lo, left_hi); },
                                     [&] { build(mid + 1, hi, right_lo, box_hi); });
            } else {
                build(lo, mid, box_lo, left_hi);
                build(mid + 1, hi, right_lo, box_hi);
            }
        }

        // A point beyond the splitting plane lies at least the plane's distance away, also in
        // floating point (rounding is monotone): the far side is skipped only where that distance
        // squared exceeds the best so far, so a point as near as the best, with a lower id, is
        // never missed.
        void nearest(std::size_t lo, std::size_t hi, const Eigen::Vector3d& p, Best& best) const {
            if (hi - lo <= kLeaf) {
                for (std::size_t i = lo; i < hi; ++i) best.consider(entries[i], p);
                return;
            }
            const std::size_t mid = (lo + hi) / 2;
            const Entry& split = entries[mid];
            best.consider(split, p);
            const double diff = p[split.axis] - split.p[split.axis];
            const bool left_first = diff <= 0.0;
            nearest(left_first ? lo : mid + 1, left_first ? mid : hi, p, best);
            if (diff * diff > best.d) return;
            nearest(left_first ? mid + 1 : lo, left_first ? hi : mid, p, best);
        }

        template <class Test>
        bool any_within(std::size_t lo, std::size_t hi, const Eigen::Vector3d& p, double r2, Test& test) const {
            if (hi - lo <= kLeaf) {
                for (std::size_t i = lo; i < hi; ++i)
                    if ((entries[i].p - p).squaredNorm() <= r2 && test(entries[i].id, entries[i].p)) return true;
                return false;
            }
            const std::size_t mid = (lo + hi) / 2;
            const Entry& split = entries[mid];
            if ((split.p - p).squaredNorm() <= r2 && test(split.id, split.p)) return true;
            const double diff = p[split.axis] - split.p[split.axis];
            // Each side holds points no nearer than the plane on the other; a side is searched
            // where the plane lies within r.
            if (diff <= 0.0 || diff * diff <= r2)
                if (any_within(lo, mid, p, r2, test)) return true;
            if (diff >= 0.0 || diff * diff <= r2)
                if (any_within(mid + 1, hi, p, r2, test)) return true;
            return false;
        }
    };

    std::vector<Entry> run_;
    std::vector<Tree> trees_;  // per slot s: empty, or about kRun·2^s points (a merge's, or those given at once)
};

}  // namespace skelseg
