// The .vdb files we write open with OpenVDB itself, with the grids and transform we promise.
#include "test_support.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <openvdb/openvdb.h>

using namespace skelseg;

TEST(VdbIO, MaskAndFieldReadBackWithOpenVdb) {
    skelseg::test::TempDir dir;
    const ShapeResult s = make_shape("dumbbell");
    VoxelizeOptions vo;
    vo.resolution = 40;
    vo.padding = 4;
    const VoxelizeResult vox = voxelize(soup_of(s.mesh), vo);
    const ForceField field = compute_field(vox.mask);
    write_mask_vdb(dir / "mask.vdb", vox.mask);
    write_field_vdb(dir / "field.vdb", field);

    openvdb::initialize();
    openvdb::io::File mask_file((dir / "mask.vdb").string());
    mask_file.open();
    auto interior = openvdb::gridPtrCast<openvdb::BoolGrid>(mask_file.readGrid("interior"));
    ASSERT_TRUE(interior);
    EXPECT_EQ(interior->activeVoxelCount(), vox.mask.count);
    EXPECT_NEAR(interior->voxelSize()[0], vox.mask.geom.voxel_size, 1e-12);

    openvdb::io::File field_file((dir / "field.vdb").string());
    field_file.open();
    auto force = openvdb::gridPtrCast<openvdb::Vec3SGrid>(field_file.readGrid("force"));
    auto div = openvdb::gridPtrCast<openvdb::FloatGrid>(field_file.readGrid("divergence"));
    ASSERT_TRUE(force && div);
    EXPECT_EQ(force->activeVoxelCount(), vox.mask.count);
    // A voxel's world position and force survive the round trip.
    const auto& g = field.geom;
    for (std::size_t v = 0; v < g.size(); v += 97) {
        if (!field.interior[v]) continue;
        const auto [i, j, k] = g.coords(v);
        const Eigen::Vector3d w = g.world(i, j, k);
        const openvdb::Coord c = force->transform().worldToIndexCellCentered(openvdb::Vec3d(w.x(), w.y(), w.z()));
        const auto f = force->getConstAccessor().getValue(c);
        ASSERT_EQ(f.x(), field.force[v].x());
        ASSERT_EQ(f.z(), field.force[v].z());
        ASSERT_EQ(div->getConstAccessor().getValue(c), field.divergence[v]);
    }
}
