#pragma once
//! Disjoint sets with path halving and union by size, over fewer than 2³² elements (the meshes'
//! int indices), 8 bytes each.

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <utility>
#include <vector>

namespace skelseg {

class UnionFind {
public:
    explicit UnionFind(std::size_t n) : parent_(checked(n)), size_(n, 1) {
        std::iota(parent_.begin(), parent_.end(), std::uint32_t{0});
    }

    std::size_t find(std::size_t x) {
        auto i = static_cast<std::uint32_t>(x);
        while (parent_[i] != i) i = parent_[i] = parent_[parent_[i]];
        return i;
    }
    //! Joins the sets of a and b; returns false if they were one set already.
    bool unite(std::size_t a, std::size_t b) {
        a = find(a);
        b = find(b);
        if (a == b) return false;
        if (size_[a] < size_[b]) std::swap(a, b);
        parent_[b] = static_cast<std::uint32_t>(a);
        size_[a] += size_[b];
        return true;
    }

private:
    static std::size_t checked(std::size_t n) {
        if (n > std::size_t{0xffffffffu}) throw std::length_error("UnionFind: 2^32 elements or more");
        return n;
    }
    std::vector<std::uint32_t> parent_;
    std::vector<std::uint32_t> size_;
};

}  // namespace skelseg
