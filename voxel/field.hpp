#pragma once
//! The repulsive potential field (docs/method.md §2, after Cornea et al. 2005) and its divergence.
//!
//! Charges sit on the boundary of the object grown by `charge_layers` voxel layers. At every
//! interior voxel R the force is F(R) = Σ_s (R − P_s) / |R − P_s|^(m+1) over all charges (no
//! cut-off), then normalized; boundary-layer voxels take the normalized mean of their interior
//! 26-neighbours. Two ways to the same sum: `Direct` (the reference, O(interior × charges)) and
//! `Fft` (an exact circular convolution on a zero-padded grid, O(G log G)).

#include "core/config.hpp"
#include "core/options.hpp"
#include "voxel/grid.hpp"
#include "voxel/voxelize.hpp"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace skelseg {

//! Auto: the direct sum where it costs less than the transforms (small grids), else the FFT;
//! chosen from the grid alone, so the same input always takes the same method.
enum class FieldMethod { Auto, Direct, Fft };

//! The field's options (charges.* and field.* keys, docs/method.md §2).
struct FieldOptions {
    int order = 6;                           //!< m: each charge contributes magnitude 1/r^m
    int charge_layers = 1;                   //!< layers the object grows by before charges are placed
    FieldMethod method = FieldMethod::Auto;  //!< the sum: direct, FFT, or chosen from the grid
    double max_memory_gb = 8.0;              //!< refuse an Fft grid whose estimated peak exceeds this

    //! Throws ConfigError for a field outside its key's range (compute_field calls it).
    void validate() const;
};

//! The unit repulsive force and its divergence on a voxel grid.
struct ForceField {
    GridGeometry geom;                      //!< the grid
    std::vector<std::uint8_t> interior;     //!< the mask the field was computed on
    std::vector<Eigen::Vector3f> force;     //!< unit force per voxel; zero outside the interior
    std::vector<float> divergence;          //!< div F per voxel; zero outside the interior
    std::size_t interior_voxels = 0;        //!< voxels of the mask
    std::size_t charge_voxels = 0;          //!< charges summed over
    std::size_t boundary_layer_voxels = 0;  //!< interior voxels given their neighbours' mean
    std::size_t zero_force_voxels = 0;      //!< interior voxels whose force is below the floor
    double zero_force_floor = 0.0;          //!< 1e-10 of the largest raw force
    FieldMethod method = FieldMethod::Fft;  //!< the method used (Auto resolved)
    std::size_t working_bytes = 0;          //!< memory the sum itself used (Fft: FFT buffers)
    double seconds_charges = 0.0;           //!< seconds placing the charges
    double seconds_sum = 0.0;               //!< seconds of the sum
    double seconds_post = 0.0;              //!< seconds normalizing and of the divergence
};

//! Charge voxels (grid coordinates) for a mask, in grid storage order. The grid must leave
//! `layers` + 1 empty voxels around the object (voxelize pads for that).
std::vector<std::array<int, 3>> charge_voxels(const InteriorMask& mask, int layers);

//! Padded FFT grid lengths (x, y, z) for a grid: even, at least twice each dimension, with no
//! prime factor above 7.
std::array<int, 3> fft_lengths(const GridGeometry& geom);

//! The method Auto takes for `interior` voxels and these charges on `geom`: Direct when interior ×
//! charges is below 64 times the padded transform size (the two methods' costs per pair term and
//! per transform voxel: docs/method.md §2), else Fft.
FieldMethod auto_field_method(const GridGeometry& geom, std::size_t interior,
                              const std::vector<std::array<int, 3>>& charges);

//! Estimated peak memory in bytes of computing a field on `geom` with `method`, outputs
//! included (Auto counts as Fft, its largest case): for Fft, 3 complex arrays compact in y and z
//! (48·(Lx/2+1)·Dy·Dz bytes) + three reduced kernels (24·(Lx/2+1)(Ly/2+1)(Lz/2+1)) + 17 bytes per
//! grid voxel + 24 per interior voxel; each thread's plane buffers (which grow with a face of the
//! grid, not its volume) are left out.
std::size_t field_memory_estimate(const GridGeometry& geom, std::size_t interior_voxels, FieldMethod method);

//! Throws ConfigError when the estimate for `interior_voxels` interior voxels on `geom` exceeds
//! options.max_memory_gb (compute_field checks this itself; callers may check before voxelizing,
//! with the grid size as a bound on the interior).
void check_field_memory(const GridGeometry& geom, std::size_t interior_voxels, const FieldOptions& options);

//! Computes the field. Throws ConfigError when Fft's estimate exceeds max_memory_gb.
ForceField compute_field(const InteriorMask& mask, const FieldOptions& options = {});

//! charges.layers, field.order, field.method, field.max_memory_gb: each key's field, default,
//! range and help.
const OptionKeys<FieldOptions>& field_keys();
//! The schema of field_keys().
ConfigSchema field_schema();
//! The keys of `skelseg voxelize` and `skelseg field`: voxel_schema() and field_schema().
const ConfigSchema& volume_schema();
//! The voxel options of a resolved config holding volume_schema() keys: padded for its
//! charges.layers.
VoxelizeOptions volume_voxelize_options(const Config& config);
//! Voxelizes `soup` for a field (a config holding volume_schema() keys): a field whose estimated
//! memory exceeds field.max_memory_gb is refused (check_field_memory) before the voxelization.
VoxelizeResult voxelize_for_field(const TriangleSoup& soup, const Config& config);
//! The field options of a resolved config holding field_schema() keys.
FieldOptions field_options(const Config& config);
//! The method's config name.
const char* to_string(FieldMethod method);

//! Angle in degrees between two vectors (0 when either is zero).
double angle_degrees(const Eigen::Vector3f& a, const Eigen::Vector3f& b);

//! Writes the field as OpenVDB grids: "force" (Vec3f, unit), "divergence" (float) and
//! "interior" (bool), atomically.
void write_field_vdb(const std::filesystem::path& path, const ForceField& field);

}  // namespace skelseg
