#pragma once
//! Voxelization of a mesh into an interior mask (docs/method.md §1).

#include "core/config.hpp"
#include "core/mesh.hpp"
#include "core/options.hpp"
#include "voxel/crossings.hpp"
#include "voxel/grid.hpp"
#include "voxel/topology.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace skelseg {

//! Where the voxel lattice is anchored (voxel.anchor).
enum class LatticeAnchor {
    World,  //!< at the world's origin: voxel centres at multiples of the voxel size
    Box,    //!< at the mesh's bounding box (voxel.phase): the lattice moves with the mesh
};

//! voxel.method: how the interior is found (docs/method.md §1).
enum class VoxelizeMethod {
    Auto,      //!< LevelSet for closed, manifold, one-component meshes (after hole filling); Shell otherwise
    LevelSet,  //!< OpenVDB's signed distance (meshToLevelSet); interior = negative distance
    Shell,     //!< unsigned-distance shell + exterior flood fill, for open or broken meshes
    //! Closed surfaces: the exact winding number at each centre from the surface's crossings with
    //! the grid lines (interior_by_crossings); no level set
    Crossings,
};

//! The voxelization's options (voxel.* keys).
struct VoxelizeOptions {
    int resolution = 96;                          //!< voxels along the longest bounding-box side
    double size = 0.0;                            //!< voxel edge in world units (0: the longest side / resolution)
    int padding = 3;                              //!< empty voxels beyond the bounding box (≥ charge layers + 2)
    LatticeAnchor anchor = LatticeAnchor::World;  //!< voxel.anchor
    double phase = 0.5;             //!< Box: the bounding box's lowest corner, in voxels past a centre (voxel.phase)
    double shell = 1.0;             //!< Shell: half thickness of the shell around the surface, in voxels
    bool fill_holes = true;         //!< close boundary loops (centroid fans) before voxelizing
    int min_component = 8;          //!< interior components smaller than this many voxels are removed
    bool correct_sign = false;      //!< LevelSet: the surface's crossings decide where the sign test errs
    bool carve_gaps = false;        //!< LevelSet: keep gaps thinner than a voxel open (voxel/crossings.hpp)
    bool fill_perforations = true;  //!< LevelSet, closed surface: fill holes sampling made in thin parts
    VoxelizeMethod method = VoxelizeMethod::Auto;  //!< voxel.method

    //! Throws ConfigError for a field outside its voxel.* key's range, or a negative padding
    //! (voxelize calls it).
    void validate() const;
};

//! A voxelized mesh: its interior and what voxelizing did.
struct VoxelizeResult {
    InteriorMask mask;                                 //!< the interior
    VoxelizeMethod method = VoxelizeMethod::LevelSet;  //!< the method actually used
    std::size_t shell_voxels = 0;                      //!< Shell: voxels within the shell
    std::size_t holes_filled = 0;                      //!< boundary loops closed before voxelizing
    std::size_t specks_removed = 0;                    //!< components below min_component removed
    CrossingCorrection gaps;                           //!< LevelSet: gaps thinner than a voxel opened
    PerforationFill perforations;                      //!< LevelSet: holes of thin parts filled
    double seconds = 0.0;                              //!< the voxelization's time
    //! The topology of `mask` where voxelize counted it on the way (filling perforations), so that
    //! the interior volume need not count it again; not kept in the stage cache.
    std::optional<VoxelTopology> topology;
};

//! Voxelizes the soup. Throws InputError when the Shell method's exterior flood leaks into the
//! object (holes wider than the shell) and the interior comes out empty or tiny; the message
//! names voxel.shell.
VoxelizeResult voxelize(const TriangleSoup& input, const VoxelizeOptions& o = {});

//! The grid voxelize() will use for this soup and these options.
GridGeometry voxel_grid(const TriangleSoup& soup, const VoxelizeOptions& options);

//! voxel.* keys: each key's field, default, range and help.
const OptionKeys<VoxelizeOptions>& voxel_keys();
//! The schema of voxel_keys().
ConfigSchema voxel_schema();
//! The padding voxelize needs around the bounding box for the field's charge layers and the shell.
int voxel_padding(int charge_layers, double shell);
//! Options from a resolved config holding voxel_schema() keys; padding from `charge_layers`.
VoxelizeOptions voxelize_options(const Config& config, int charge_layers);

//! The method's config name.
const char* to_string(VoxelizeMethod method);

//! Voxel counts of the 6-connected components of the interior, largest first.
std::vector<std::size_t> interior_components(const InteriorMask& mask);

//! Writes the mask as an OpenVDB BoolGrid named "interior" (world transform included), atomically.
void write_mask_vdb(const std::filesystem::path& path, const InteriorMask& mask);

}  // namespace skelseg
