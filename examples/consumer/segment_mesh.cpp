// Segments a mesh through skelseg's C++ API at the defaults, optionally with KEY=VALUE
// parameters as `skelseg segment --set` takes them, and prints the part count and each
// face's label count: segment_mesh MESH [KEY=VALUE ...]
#include <skelseg/core/config.hpp>
#include <skelseg/core/errors.hpp>
#include <skelseg/core/mesh_io.hpp>
#include <skelseg/core/version.hpp>
#include <skelseg/pipeline/segment.hpp>

#include <cstdio>
#include <exception>
#include <string>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: segment_mesh MESH [KEY=VALUE ...]\n");
        return 2;
    }
    try {
        const skelseg::LoadedMesh mesh = skelseg::load_mesh(argv[1]);
        skelseg::Config config(skelseg::segment_schema());
        for (int i = 2; i < argc; ++i) {
            const std::string kv = argv[i];
            const auto eq = kv.find('=');
            if (eq == std::string::npos) throw skelseg::InputError("expected KEY=VALUE, got '" + kv + "'");
            config.set_from_string(kv.substr(0, eq), kv.substr(eq + 1));
        }
        const skelseg::SegmentResult result = skelseg::segment_mesh(mesh.mesh.tri, config);
        std::printf("skelseg %s: %zu faces, %zu parts\n", skelseg::version(), result.labels.size(), result.parts);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "segment_mesh: %s\n", e.what());
        return 1;
    }
}
