#pragma once
//! Trilinear sampling of a unit force field at continuous voxel-index coordinates.

#include "voxel/field.hpp"

#include <Eigen/Core>

#include <cmath>

namespace skelseg {

class FieldSampler {
public:
    explicit FieldSampler(const ForceField& field) : f_(field) {}

    //! Trilinear interpolation of the corner forces (zero at non-interior corners).
    Eigen::Vector3d at(const Eigen::Vector3d& p) const {
        const auto& d = f_.geom.dims;
        const int i = static_cast<int>(std::floor(p.x())), j = static_cast<int>(std::floor(p.y())),
                  k = static_cast<int>(std::floor(p.z()));
        const double u = p.x() - i, v = p.y() - j, w = p.z() - k;
        Eigen::Vector3d out = Eigen::Vector3d::Zero();
        for (int c = 0; c < 8; ++c) {
            const int a = i + (c & 1), b = j + (c >> 1 & 1), e = k + (c >> 2 & 1);
            if (a < 0 || b < 0 || e < 0 || a >= d[0] || b >= d[1] || e >= d[2]) continue;
            out += corner_weight(c, u, v, w) * f_.force[f_.geom.index(a, b, e)].cast<double>();
        }
        return out;
    }

    //! Trilinear weight of a cell's corner c (bit 0: +x, bit 1: +y, bit 2: +z) at the fractions
    //! (u, v, w) of a point in the cell.
    static double corner_weight(int c, double u, double v, double w) {
        return ((c & 1) ? u : 1 - u) * ((c >> 1 & 1) ? v : 1 - v) * ((c >> 2 & 1) ? w : 1 - w);
    }

    //! Whether the voxel nearest p is interior.
    bool inside(const Eigen::Vector3d& p) const {
        const int i = static_cast<int>(std::lround(p.x())), j = static_cast<int>(std::lround(p.y())),
                  k = static_cast<int>(std::lround(p.z()));
        return f_.geom.contains(i, j, k) && f_.interior[f_.geom.index(i, j, k)] != 0;
    }

    //! Central-difference Jacobian of the interpolated field.
    Eigen::Matrix3d jacobian(const Eigen::Vector3d& p, double h) const { return central_jacobian(*this, p, h); }

    //! Central-difference Jacobian of any sampler's at(), step h.
    template <class Sampler>
    static Eigen::Matrix3d central_jacobian(const Sampler& s, const Eigen::Vector3d& p, double h) {
        Eigen::Matrix3d J;
        for (int c = 0; c < 3; ++c) {
            Eigen::Vector3d e = Eigen::Vector3d::Zero();
            e[c] = h;
            J.col(c) = (s.at(p + e) - s.at(p - e)) / (2 * h);
        }
        return J;
    }

    const ForceField& field() const { return f_; }

private:
    const ForceField& f_;
};

}  // namespace skelseg
