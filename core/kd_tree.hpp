#pragma once
//! A static k-d tree over 3-D points (see KdTree).

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace skelseg {

//! A static k-d tree over 3-D points: exact nearest-point queries in about log n steps, whatever
//! the points' density (a bucket grid scans every point within the query's distance, which grows
//! with the tessellation's density). The tree is the same at any thread count.
class KdTree {
public:
    //! Builds the tree over a copy of the points (in the tree's order, for locality).
    explicit KdTree(const std::vector<Eigen::Vector3d>& points);

    //! The index of the point nearest p by (p − q).squaredNorm(); of several as near, the lowest
    //! index; −1 when there are no points.
    int nearest(const Eigen::Vector3d& p) const;

    //! The number of points.
    std::size_t size() const { return entry_.size(); }

private:
    struct Entry {
        Eigen::Vector3d p;
        int index = 0;
        std::uint8_t axis = 0;  // where the entry splits a range: its axis
    };
    // Entries [lo, hi): the one at mid = (lo + hi) / 2 splits them along its axis at its own
    // coordinate, those before mid no greater, those after no smaller; `box` bounds them.
    void build(std::size_t lo, std::size_t hi, Eigen::Vector3d box_lo, Eigen::Vector3d box_hi);
    void search(std::size_t lo, std::size_t hi, const Eigen::Vector3d& p, int& best, double& best_d) const;

    std::vector<Entry> entry_;  // in tree order
};

}  // namespace skelseg
