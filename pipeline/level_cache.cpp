#include "pipeline/level_cache.hpp"

#include "core/program_id.hpp"
#include "voxel/field.hpp"

#include <fmt/format.h>

#include <array>
#include <type_traits>

namespace skelseg {

namespace {

// One function per cached type lists its fields, for writing and reading alike (`a` is an Out or
// an In; writing passes the value through a const_cast, reading fills it).
struct Out {
    ByteWriter w;
    template <class T>
    void raw(const T& v) {
        w.value(v);
    }
    void bulk(const void* data, std::size_t bytes) { w.append(data, bytes); }
    template <class T>
    std::size_t size(const std::vector<T>& v) {
        w.count(v.size());
        return v.size();
    }
};

struct In {
    ByteReader r;
    template <class T>
    void raw(T& v) {
        r.value(v);
    }
    void bulk(void* data, std::size_t bytes) { r.take(data, bytes); }
    template <class T>
    std::size_t size(std::vector<T>& v) {
        v.resize(r.count(1));  // every element takes at least a byte
        return v.size();
    }
};

template <class>
constexpr bool kIsVector = false;
template <class T>
constexpr bool kIsVector<std::vector<T>> = true;

template <class A, class T>
void io(A& a, T& v);

template <class A>
void fields(A& a, Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) io(a, v[i]);
}
template <class A>
void fields(A& a, Eigen::Matrix3d& m) {
    for (int i = 0; i < 9; ++i) io(a, m.data()[i]);
}
template <class A>
void fields(A& a, std::pair<int, int>& p) {
    io(a, p.first);
    io(a, p.second);
}
template <class A>
void fields(A& a, InteriorMask& m) {
    io(a, m.geom);
    io(a, m.inside);
    io(a, m.count);
}
template <class A>
void fields(A& a, VoxelizeResult& v) {
    io(a, v.mask);
    io(a, v.method);
    io(a, v.shell_voxels);
    io(a, v.holes_filled);
    io(a, v.specks_removed);
    io(a, v.gaps);
    io(a, v.perforations);
    io(a, v.seconds);
}
template <class A>
void fields(A& a, CriticalPoint& c) {
    io(a, c.position);
    io(a, c.type);
    io(a, c.eigenvalues);
    io(a, c.eigenvectors);
}
template <class A>
void fields(A& a, SkeletonGraph& g) {
    io(a, g.points);
    io(a, g.edges);
    io(a, g.critical_point);
}
template <class A>
void fields(A& a, SkeletonBranch& b) {
    io(a, b.points);
    io(a, b.type);
    io(a, b.priority);
    io(a, b.ring);
    io(a, b.on_cycle);
}
template <class A>
void fields(A& a, SkeletonAnalysis& s) {
    io(a, s.degree);
    io(a, s.node_type);
    io(a, s.centricity);
    io(a, s.branches);
    io(a, s.components);
    io(a, s.rings);
}
template <class A>
void fields(A& a, SkeletonResult& s) {
    io(a, s.critical_points);
    io(a, s.graph);
    io(a, s.analysis);
    io(a, s.core_traces);
    io(a, s.level1_seeds);
    io(a, s.level1_traces);
    io(a, s.bridges);
    io(a, s.connections);
    io(a, s.connection_points);
    io(a, s.extensions);
    io(a, s.pruned);
    io(a, s.sheet_spurs);
    io(a, s.trace_ends);
    io(a, s.duplicate_edges);
    io(a, s.voxel_components);
    io(a, s.component_rings);
    io(a, s.ring_target);
    io(a, s.ring_breaking);
    io(a, s.smoothing_max_move);
    io(a, s.smoothing_length_before);
    io(a, s.smoothing_length_after);
    io(a, s.seconds_topology);
    io(a, s.seconds_critical);
    io(a, s.seconds_core);
    io(a, s.seconds_level1);
    io(a, s.seconds_graph);
    io(a, s.seconds_smooth);
}
template <class A>
void fields(A& a, UpstreamLevel& u) {
    io(a, u.vox);
    io(a, u.skeleton);
}

template <class A, class T>
void io(A& a, T& v) {
    if constexpr (kIsVector<T>) {
        const std::size_t n = a.size(v);
        if constexpr (std::is_trivially_copyable_v<typename T::value_type>) {
            if (n > 0) a.bulk(v.data(), n * sizeof(typename T::value_type));
        } else {
            for (std::size_t i = 0; i < n; ++i) io(a, v[i]);
        }
    } else if constexpr (std::is_trivially_copyable_v<T>) {
        a.raw(v);
    } else {
        fields(a, v);
    }
}

}  // namespace

const OptionKeys<CacheOptions>& cache_keys() {
    using O = CacheOptions;
    static const auto keys =
        OptionKeys<O>()
            .flag("cache.enable", &O::enable,
                  "reuse voxelize, field and skeleton results from cache.dir (false: compute every time)")
            .text(
                "cache.dir", &O::dir, {},
                "a folder for the voxelize, field and skeleton results of every part, reused by runs with the same "
                "mesh, "
                "upstream parameters and program (empty: none for segment; run and sweep keep one beside their output)")
            .machine()
            .number("cache.max_mb", &O::max_mb, 1, 1 << 24,
                    "the cache folder's size limit in MiB (least recently used entries go first)")
            .machine();
    return keys;
}

ConfigSchema cache_schema() {
    return cache_keys().schema();
}

CacheKey upstream_key(const TriangleSoup& soup, const VoxelizeOptions& voxel, const FieldOptions& field,
                      const SkeletonOptions& skeleton, long genus_cap) {
    CacheKeyBuilder b;
    b.text("upstream-level").text(program_id());
    b.value(static_cast<std::uint64_t>(soup.points.size()));
    for (const auto& p : soup.points) b.value(p.x()).value(p.y()).value(p.z());
    b.value(static_cast<std::uint64_t>(soup.triangles.size()));
    for (const auto& t : soup.triangles) b.value(t);
    // Each key with its value as a config writes it.
    static const ConfigSchema schema = voxel_schema().merge(field_schema()).merge(skeleton_schema());
    Config values(schema);
    voxel_keys().write(voxel, values);
    field_keys().write(field, values);
    skeleton_keys().write(skeleton, values);
    for (const auto& p : schema.params()) b.text(p.key).text(values.get_text(p.key));
    b.value(genus_cap);
    return b.key();
}

std::string encode_upstream(const UpstreamLevel& level) {
    Out out;
    io(out, const_cast<UpstreamLevel&>(level));
    return out.w.release();
}

UpstreamLevel decode_upstream(std::string_view bytes) {
    In in{ByteReader(bytes)};
    UpstreamLevel level;
    io(in, level);
    if (!in.r.done()) throw CacheFormatError("bytes after the level");
    return level;
}

std::optional<StageCache> stage_cache(const CacheOptions& o) {
    if (!o.enable || o.dir.empty()) return std::nullopt;
    return StageCache(o.dir, static_cast<std::uint64_t>(o.max_mb) << 20);
}

}  // namespace skelseg
