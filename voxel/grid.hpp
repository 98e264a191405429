#pragma once
//! Dense voxel grids as plain value types, shared by the volumetric stages. No OpenVDB here:
//! stages hand each other these; OpenVDB stays inside voxel/ .cpp files.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace skelseg {

//! The six face neighbours of a voxel (6-connectivity).
inline constexpr std::array<std::array<int, 3>, 6> kFaceNeighbours = {
    {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}}};

//! The 26 neighbours of a voxel (26-connectivity), z slowest, x fastest.
inline constexpr std::array<std::array<int, 3>, 26> kAllNeighbours = [] {
    std::array<std::array<int, 3>, 26> n{};
    std::size_t i = 0;
    for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (dx != 0 || dy != 0 || dz != 0) n[i++] = {dx, dy, dz};
    return n;
}();

//! The voxel index nearest a continuous index coordinate: std::lround's rounding (halves away
//! from zero) without its library call, for the inner loops that sample grids. Exact for
//! |x| < 2³¹ (x − trunc(x) is exact in floating point); farther coordinates lie outside any grid
//! and give INT_MIN or INT_MAX.
inline int nearest_index(double x) {
    if (!(x > -2147483648.0 && x < 2147483647.0)) return x > 0 ? 2147483647 : -2147483647 - 1;
    const int t = static_cast<int>(x);
    const double f = x - static_cast<double>(t);
    // Without branches: the fraction's side is a coin toss along a sampled line or plane.
    return t + static_cast<int>(f >= 0.5) - static_cast<int>(f <= -0.5);
}

//! Where a dense grid sits. Voxel (i, j, k) has its centre at (offset + (i, j, k)) · voxel_size in
//! world space, exactly as OpenVDB's linear transform with that voxel size maps index
//! coordinate offset + (i, j, k). Storage is x-fastest: index = (k · ny + j) · nx + i.
struct GridGeometry {
    std::array<int, 3> dims{0, 0, 0};    //!< voxels per axis
    std::array<int, 3> offset{0, 0, 0};  //!< OpenVDB index coordinate of voxel (0, 0, 0)
    double voxel_size = 1.0;             //!< world length of a voxel's side
    //! World position of OpenVDB index (0, 0, 0). voxel_grid puts it by the mesh's bounding box,
    //! so that the lattice moves with the mesh.
    std::array<double, 3> origin{0.0, 0.0, 0.0};

    //! Voxels in the grid.
    std::size_t size() const {
        return static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) *
               static_cast<std::size_t>(dims[2]);
    }
    //! Storage index of voxel (i, j, k).
    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * static_cast<std::size_t>(dims[1]) + static_cast<std::size_t>(j)) *
                   static_cast<std::size_t>(dims[0]) +
               static_cast<std::size_t>(i);
    }
    //! Whether (i, j, k) lies in the grid.
    bool contains(int i, int j, int k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < dims[0] && j < dims[1] && k < dims[2];
    }
    //! The voxel (i, j, k) of a storage index.
    std::array<int, 3> coords(std::size_t idx) const {
        const auto nx = static_cast<std::size_t>(dims[0]), ny = static_cast<std::size_t>(dims[1]);
        return {static_cast<int>(idx % nx), static_cast<int>(idx / nx % ny), static_cast<int>(idx / (nx * ny))};
    }
    //! World position of continuous index coordinates (voxel centres at integers).
    Eigen::Vector3d world(const Eigen::Vector3d& index) const {
        return Eigen::Vector3d(origin[0], origin[1], origin[2]) +
               (index + Eigen::Vector3d(offset[0], offset[1], offset[2])) * voxel_size;
    }
    //! World position of a voxel centre.
    Eigen::Vector3d world(int i, int j, int k) const { return world(Eigen::Vector3d(i, j, k)); }
    //! Continuous index coordinates (voxel centres at integers) of a world point.
    Eigen::Vector3d to_index(const Eigen::Vector3d& p) const {
        return (p - Eigen::Vector3d(origin[0], origin[1], origin[2])) / voxel_size -
               Eigen::Vector3d(offset[0], offset[1], offset[2]);
    }
};

//! The voxels inside an object. One byte per voxel of geom (1 inside, 0 outside).
struct InteriorMask {
    GridGeometry geom;                 //!< the grid
    std::vector<std::uint8_t> inside;  //!< per voxel, storage order
    std::size_t count = 0;             //!< number of inside voxels

    //! Whether voxel (i, j, k) is inside (false outside the grid).
    bool at(int i, int j, int k) const { return geom.contains(i, j, k) && inside[geom.index(i, j, k)] != 0; }
    //! Interior volume in world units.
    double volume() const { return static_cast<double>(count) * geom.voxel_size * geom.voxel_size * geom.voxel_size; }
};

}  // namespace skelseg
