#pragma once
// Interior masks from an analytic inside test, for field and skeleton tests with exact geometry.

#include "voxel/grid.hpp"

#include <array>
#include <functional>

namespace skelseg::test {

//! A mask of dims voxels (centres at integer coordinates) holding the voxels where inside(x, y, z).
inline InteriorMask analytic_mask(std::array<int, 3> dims, const std::function<bool(double, double, double)>& inside) {
    InteriorMask m;
    m.geom.dims = dims;
    m.inside.resize(m.geom.size());
    for (int k = 0; k < dims[2]; ++k)
        for (int j = 0; j < dims[1]; ++j)
            for (int i = 0; i < dims[0]; ++i) {
                const bool in = inside(i, j, k);
                m.inside[m.geom.index(i, j, k)] = in;
                m.count += in;
            }
    return m;
}

}  // namespace skelseg::test
