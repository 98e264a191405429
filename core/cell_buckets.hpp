#pragma once
//! Points bucketed in cubic cells of a given size, for "pairs closer than about one cell" queries.

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace skelseg {

template <class Id>
class CellBuckets {
public:
    explicit CellBuckets(double cell) : cell_(cell) {}

    void add(const Eigen::Vector3d& p, Id id) { buckets_[key(cell_of(p))].push_back(id); }

    //! Calls visit(id) for every id in the 27 cells around p's, z slowest, x fastest, each cell's
    //! ids in the order they were added.
    template <class Visit>
    void for_each_near(const Eigen::Vector3d& p, Visit&& visit) const {
        const auto c = cell_of(p);
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx) {
                    auto it = buckets_.find(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                    if (it == buckets_.end()) continue;
                    for (const Id& id : it->second) visit(id);
                }
    }

private:
    std::array<long, 3> cell_of(const Eigen::Vector3d& p) const {
        return {static_cast<long>(std::floor(p.x() / cell_)), static_cast<long>(std::floor(p.y() / cell_)),
                static_cast<long>(std::floor(p.z() / cell_))};
    }
    static std::uint64_t key(const std::array<long, 3>& c) {
        return (static_cast<std::uint64_t>(c[0] & 0x1fffff) << 42) |
               (static_cast<std::uint64_t>(c[1] & 0x1fffff) << 21) | static_cast<std::uint64_t>(c[2] & 0x1fffff);
    }

    double cell_;
    std::unordered_map<std::uint64_t, std::vector<Id>> buckets_;
};

}  // namespace skelseg
