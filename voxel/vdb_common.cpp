#include "voxel/vdb_common.hpp"

#include "core/atomic_file.hpp"
#include "core/errors.hpp"

#include <fmt/format.h>

#include <mutex>

namespace skelseg {

void init_openvdb() {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::math::Transform::Ptr transform_of(const GridGeometry& geom) {
    auto xform = openvdb::math::Transform::createLinearTransform(geom.voxel_size);
    xform->postTranslate(openvdb::Vec3d(geom.origin[0], geom.origin[1], geom.origin[2]));
    return xform;
}

void write_grids_atomically(const std::filesystem::path& path, const openvdb::GridPtrVec& grids) {
    init_openvdb();
    write_atomically(path, [&](const std::filesystem::path& tmp) {
        try {
            openvdb::io::File file(tmp.string());
            file.write(grids);
            file.close();
        } catch (const openvdb::Exception& e) {
            throw FileError(fmt::format("cannot write '{}': {}", path.string(), e.what()));
        }
    });
}

}  // namespace skelseg
