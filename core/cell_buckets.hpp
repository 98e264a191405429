#pragma once
//! Points bucketed in cubic cells of a given size, for "pairs closer than about one cell" queries.

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace skelseg {

template <class Id>
class CellBuckets {
public:
    explicit CellBuckets(double cell) : cell_(cell) {}

    void add(const Eigen::Vector3d& p, Id id) {
        const std::uint64_t k = key(cell_of(p));
        if (2 * (cells_ + 1) > slots_.size()) grow();
        Slot& s = slots_[find(k)];
        const auto entry = static_cast<std::uint32_t>(ids_.size());
        ids_.push_back(id);
        next_.push_back(kNone);
        if (s.head == kNone) {
            s.key = k;
            s.head = entry;
            ++cells_;
        } else {
            next_[s.tail] = entry;
        }
        s.tail = entry;
    }

    //! Calls visit(id) for every id in the 27 cells around p's, z slowest, x fastest, each cell's
    //! ids in the order they were added.
    template <class Visit>
    void for_each_near(const Eigen::Vector3d& p, Visit&& visit) const {
        if (slots_.empty()) return;
        const auto c = cell_of(p);
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx) {
                    const Slot& s = slots_[find(key({c[0] + dx, c[1] + dy, c[2] + dz}))];
                    for (std::uint32_t e = s.head; e != kNone; e = next_[e]) visit(ids_[e]);
                }
    }

    //! Whether some id in the 27 cells around p's passes `test` (p's own cell first; stops at
    //! the first that does).
    template <class Test>
    bool any_near(const Eigen::Vector3d& p, Test&& test) const {
        if (slots_.empty()) return false;
        const auto c = cell_of(p);
        auto in_cell = [&](long dx, long dy, long dz) {
            const Slot& s = slots_[find(key({c[0] + dx, c[1] + dy, c[2] + dz}))];
            for (std::uint32_t e = s.head; e != kNone; e = next_[e])
                if (test(ids_[e])) return true;
            return false;
        };
        if (in_cell(0, 0, 0)) return true;
        for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
                for (long dx = -1; dx <= 1; ++dx)
                    if ((dx != 0 || dy != 0 || dz != 0) && in_cell(dx, dy, dz)) return true;
        return false;
    }

    //! Whether some id in the cells within `reach` cells of p's (along each axis) passes `test`;
    //! stops at the first that does.
    template <class Test>
    bool any_within_cells(const Eigen::Vector3d& p, long reach, Test&& test) const {
        if (slots_.empty()) return false;
        const auto c = cell_of(p);
        for (long dz = -reach; dz <= reach; ++dz)
            for (long dy = -reach; dy <= reach; ++dy)
                for (long dx = -reach; dx <= reach; ++dx) {
                    const Slot& s = slots_[find(key({c[0] + dx, c[1] + dy, c[2] + dz}))];
                    for (std::uint32_t e = s.head; e != kNone; e = next_[e])
                        if (test(ids_[e])) return true;
                }
        return false;
    }

private:
    static constexpr std::uint32_t kNone = 0xffffffffu;
    // One cell of the open-addressed table (linear probing, at most half full): its key and the
    // first and last of its ids, chained in the order added.
    struct Slot {
        std::uint64_t key = 0;
        std::uint32_t head = kNone, tail = kNone;
    };

    std::array<long, 3> cell_of(const Eigen::Vector3d& p) const {
        return {static_cast<long>(std::floor(p.x() / cell_)), static_cast<long>(std::floor(p.y() / cell_)),
                static_cast<long>(std::floor(p.z() / cell_))};
    }
    static std::uint64_t key(const std::array<long, 3>& c) {
        return (static_cast<std::uint64_t>(c[0] & 0x1fffff) << 42) |
               (static_cast<std::uint64_t>(c[1] & 0x1fffff) << 21) | static_cast<std::uint64_t>(c[2] & 0x1fffff);
    }
    // The slot holding key k, or the empty slot where it would go.
    std::size_t find(std::uint64_t k) const {
        const std::size_t mask = slots_.size() - 1;
        std::size_t i = static_cast<std::size_t>((k * 0x9E3779B97F4A7C15ull) >> 20) & mask;
        while (slots_[i].head != kNone && slots_[i].key != k) i = (i + 1) & mask;
        return i;
    }
    void grow() {
        std::vector<Slot> old(slots_.size() < 64 ? 128 : 2 * slots_.size());
        old.swap(slots_);
        for (const Slot& s : old)
            if (s.head != kNone) slots_[find(s.key)] = s;
    }

    double cell_;
    std::vector<Slot> slots_;
    std::size_t cells_ = 0;
    std::vector<Id> ids_;
    std::vector<std::uint32_t> next_;
};

}  // namespace skelseg
