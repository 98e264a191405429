#include "core/kd_tree.hpp"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace skelseg {
namespace {

// Ranges this small are scanned, not split.
constexpr std::size_t kLeaf = 8;
// Ranges this large build their halves on two threads.
constexpr std::size_t kParallel = std::size_t{1} << 15;

}  // namespace

KdTree::KdTree(const std::vector<Eigen::Vector3d>& points) {
    if (points.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
        throw std::length_error("KdTree: more points than an int indexes");
    entry_.resize(points.size());
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(std::numeric_limits<double>::lowest());
    for (std::size_t i = 0; i < points.size(); ++i) {
        entry_[i] = {points[i], static_cast<int>(i), 0};
        lo = lo.cwiseMin(points[i]);
        hi = hi.cwiseMax(points[i]);
    }
    build(0, entry_.size(), lo, hi);
}

// Splits along the longest side of the range's box at the median, the box's halves passed down
// (nth_element is deterministic for the same input: the tree is the same at any thread count).
void KdTree::build(std::size_t lo, std::size_t hi, Eigen::Vector3d box_lo, Eigen::Vector3d box_hi) {
    if (hi - lo <= kLeaf) return;
    Eigen::Index axis = 0;
    (box_hi - box_lo).maxCoeff(&axis);
    const std::size_t mid = (lo + hi) / 2;
    const auto first = entry_.begin();
    std::nth_element(first + static_cast<std::ptrdiff_t>(lo), first + static_cast<std::ptrdiff_t>(mid),
                     first + static_cast<std::ptrdiff_t>(hi), [axis](const Entry& a, const Entry& b) {
                         return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.index < b.index);
                     });
    entry_[mid].axis = static_cast<std::uint8_t>(axis);
    const double split = entry_[mid].p[axis];
    Eigen::Vector3d left_hi = box_hi, right_lo = box_lo;
    left_hi[axis] = split;
    right_lo[axis] = split;
    // The halves are disjoint ranges: built on the threads, the tree is the same.
    if (hi - lo >= kParallel) {
        tbb::parallel_invoke([&] { build(lo, mid, box_lo, left_hi); }, [&] { build(mid + 1, hi, right_lo, box_hi); });
    } else {
        build(lo, mid, box_lo, left_hi);
        build(mid + 1, hi, right_lo, box_hi);
    }
}

int KdTree::nearest(const Eigen::Vector3d& p) const {
    int best = -1;
    double best_d = 0.0;
    search(0, entry_.size(), p, best, best_d);
    return best;
}

// A point beyond the splitting plane lies at least the plane's distance away, also in floating
// point (rounding is monotone): the far side is skipped only where that distance squared exceeds
// the best so far, so a point as near as the best, with a lower index, is never missed.
void KdTree::search(std::size_t lo, std::size_t hi, const Eigen::Vector3d& p, int& best, double& best_d) const {
    auto consider = [&](const Entry& e) {
        const double d = (e.p - p).squaredNorm();
        if (best < 0 || d < best_d || (d == best_d && e.index < best)) {
            best = e.index;
            best_d = d;
        }
    };
    if (hi - lo <= kLeaf) {
        for (std::size_t i = lo; i < hi; ++i) consider(entry_[i]);
        return;
    }
    const std::size_t mid = (lo + hi) / 2;
    const Entry& split = entry_[mid];
    consider(split);
    const double diff = p[split.axis] - split.p[split.axis];
    const bool left_first = diff <= 0.0;
    if (left_first)
        search(lo, mid, p, best, best_d);
    else
        search(mid + 1, hi, p, best, best_d);
    if (diff * diff > best_d) return;
    if (left_first)
        search(mid + 1, hi, p, best, best_d);
    else
        search(lo, mid, p, best, best_d);
}

}  // namespace skelseg
