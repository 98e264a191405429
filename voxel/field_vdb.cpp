#include "voxel/field.hpp"
#include "voxel/vdb_common.hpp"

namespace skelseg {

void write_field_vdb(const std::filesystem::path& path, const ForceField& field) {
    init_openvdb();
    const auto& g = field.geom;
    auto force = openvdb::Vec3SGrid::create(openvdb::Vec3s(0, 0, 0));
    auto divergence = openvdb::FloatGrid::create(0.0f);
    auto interior = openvdb::BoolGrid::create(false);
    force->setName("force");
    force->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    divergence->setName("divergence");
    interior->setName("interior");
    for (auto* grid : std::initializer_list<openvdb::GridBase*>{force.get(), divergence.get(), interior.get()})
        grid->setTransform(transform_of(g));
    auto fa = force->getAccessor();
    auto da = divergence->getAccessor();
    auto ia = interior->getAccessor();
    for (int k = 0; k < g.dims[2]; ++k)
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t v = g.index(i, j, k);
                if (!field.interior[v]) continue;
                const auto c = coord_of(g, i, j, k);
                const auto& f = field.force[v];
                fa.setValue(c, openvdb::Vec3s(f.x(), f.y(), f.z()));
                da.setValue(c, field.divergence[v]);
                ia.setValue(c, true);
            }
    write_grids_atomically(path, {force, divergence, interior});
}

}  // namespace skelseg
