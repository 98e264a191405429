#include "voxel/field.hpp"

#include "core/clock.hpp"
#include "core/errors.hpp"
#include "core/progress.hpp"
#include "voxel/field_direct.hpp"
#include "voxel/voxelize.hpp"

#include <fftw3.h>
#include <fmt/format.h>
#include <sys/mman.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <type_traits>

namespace skelseg {
namespace {

bool smooth(int n) {
    for (int p : {2, 3, 5, 7})
        while (n % p == 0) n /= p;
    return n == 1;
}

// Interior voxel list in storage order.
std::vector<std::size_t> interior_list(const InteriorMask& mask) {
    std::vector<std::size_t> out;
    out.reserve(mask.count);
    for (std::size_t v = 0; v < mask.inside.size(); ++v)
        if (mask.inside[v]) out.push_back(v);
    return out;
}

// ---------------------------------------------------------------------------------- direct
std::vector<Eigen::Vector3d> direct_sum(const GridGeometry& g, const std::vector<std::size_t>& targets,
                                        const std::vector<std::array<int, 3>>& charges, int m, Progress& progress) {
    std::vector<double> cx(charges.size()), cy(charges.size()), cz(charges.size());
    for (std::size_t s = 0; s < charges.size(); ++s) {
        cx[s] = charges[s][0];
        cy[s] = charges[s][1];
        cz[s] = charges[s][2];
    }
    std::vector<Eigen::Vector3d> raw(targets.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, targets.size(), 64),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t t = r.begin(); t != r.end(); ++t) {
                              const auto [i, j, k] = g.coords(targets[t]);
                              double out[3] = {0, 0, 0};
                              detail::direct_force(m, cx.data(), cy.data(), cz.data(), charges.size(), i, j, k, out);
                              raw[t] = {out[0], out[1], out[2]};
                          }
                          progress.advance(r.size());
                      });
    return raw;
}

// ---------------------------------------------------------------------------------- fft
std::mutex& fftw_planner_mutex() {
    static std::mutex m;
    return m;
}

// FFTW's threaded plans split each loop into a fixed number of jobs; they run here as TBB tasks
// (FFTW 3.3.9's callback) instead of on FFTW's own threads. The split is the plan's, so the
// transforms are the same at any thread count and on either runner; TBB's tasks do not
// oversubscribe the cores when several models run at once, and nothing is spawned per loop.
void fftw_parallel_loop(void* (*work)(char*), char* jobdata, std::size_t elsize, int njobs, void* /*data*/) {
    tbb::parallel_for(0, njobs, [&](int j) { work(jobdata + elsize * static_cast<std::size_t>(j)); });
}

void fftw_threads_once() {
    static std::once_flag once;
    std::call_once(once, [] {
        fftw_init_threads();
        fftw_threads_set_callback(fftw_parallel_loop, nullptr);
    });
}

// Transform buffers in 2 MB huge pages where the kernel offers them (transparent huge pages in
// madvise mode): a 128³ field touches a quarter of a gigabyte, and 4 kB page faults cost more
// than its transforms. The alignment also satisfies FFTW's SIMD alignment.
struct BufferFree {
    void operator()(void* p) const { std::free(p); }
};
template <class T>
using TransformBuffer = std::unique_ptr<T[], BufferFree>;

template <class T>
TransformBuffer<T> transform_buffer(std::size_t n) {
    constexpr std::size_t kHugePage = std::size_t{2} << 20;
    const std::size_t bytes = (sizeof(T) * std::max<std::size_t>(n, 1) + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, bytes);
    if (!p) throw std::bad_alloc();
    madvise(p, bytes, MADV_HUGEPAGE);  // advice only: without huge pages the buffer works the same
    return TransformBuffer<T>(static_cast<T*>(p));
}

// FFTW plans kept for the process, one per transform shape and thread count: making an
// FFTW_ESTIMATE plan (its search and its allocations) cost about as much as running it, and the
// parts of a hierarchy and the models of a run repeat the same padded lengths. A plan runs on new
// arrays of the same layout and alignment (the new-array execute functions, which FFTW allows
// from any thread); every buffer here is 2 MB aligned. The plan for a shape is the one
// FFTW_ESTIMATE makes for it, so the transforms are those a fresh plan would compute.
class PlanCache {
public:
    using Key = std::array<long, 9>;
    //! A plan in use stays alive though the cache lets it go.
    using Plan = std::shared_ptr<std::remove_pointer_t<fftw_plan>>;

    static PlanCache& instance() {
        static PlanCache cache;
        return cache;
    }
    PlanCache(const PlanCache&) = delete;
    PlanCache& operator=(const PlanCache&) = delete;
    ~PlanCache() = default;

    //! The plan of `key`, made by make() (under the planner's lock) the first time.
    template <class Make>
    Plan get(const Key& key, int threads, Make&& make) {
        Plan evicted;  // let go after the lock (a plan's deleter takes it)
        const std::lock_guard lock(fftw_planner_mutex());
        if (const auto it = plans_.find(key); it != plans_.end()) return it->second;
        if (plans_.size() >= kMostPlans) {  // the oldest goes; a shape seen once rarely returns
            evicted = std::move(plans_.at(order_.front()));
            plans_.erase(order_.front());
            order_.erase(order_.begin());
        }
        fftw_plan_with_nthreads(threads);
        const fftw_plan made = make();
        SKELSEG_ASSERT(made, "FFTW could not plan a field transform");
        Plan plan(made, [](fftw_plan p) {
            const std::lock_guard destroying(fftw_planner_mutex());
            fftw_destroy_plan(p);
        });
        plans_.emplace(key, plan);
        order_.push_back(key);
        return plan;
    }

private:
    // The planner's lock is made first, so that it outlives the cache at exit.
    PlanCache() { fftw_planner_mutex(); }
    static constexpr std::size_t kMostPlans = 96;
    std::map<Key, Plan> plans_;
    std::vector<Key> order_;
};

// The padded transform grid over the charges' bounding box: charges enclose every target, so
// that box is all the grid the sum needs. The charges and the targets fill only the first D of
// each length L ≥ 2D, so every array kept whole holds D1 × D2 lines along x (compact); only one
// x-frequency plane at a time is held at the full L1 × L2.
struct FftLayout {
    std::array<int, 3> lo{};  // the box's lowest voxel in the grid
    std::array<int, 3> L{};   // transform lengths
    std::array<int, 3> M{};   // L / 2
    std::array<int, 3> D{};   // the box's extents: where charges and targets lie
    std::size_t hx = 0;       // complex x-length
    std::size_t d1 = 0, d2 = 0;
    std::size_t nc = 0;     // complex values of a compact array: hx · D1 · D2
    std::size_t row = 0;    // padded real row length of in-place x transforms
    std::size_t plane = 0;  // complex values of one x-frequency plane: L1 · L2

    FftLayout(const GridGeometry& g, const std::vector<std::array<int, 3>>& charges) {
        lo = {g.dims[0], g.dims[1], g.dims[2]};
        std::array<int, 3> hi = {0, 0, 0};
        for (const auto& c : charges)
            for (std::size_t a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], c[a]);
                hi[a] = std::max(hi[a], c[a]);
            }
        GridGeometry box;
        for (std::size_t a = 0; a < 3; ++a) box.dims[a] = std::max(1, hi[a] - lo[a] + 1);
        D = box.dims;
        L = fft_lengths(box);
        M = {L[0] / 2, L[1] / 2, L[2] / 2};
        hx = static_cast<std::size_t>(L[0] / 2) + 1;
        d1 = static_cast<std::size_t>(D[1]);
        d2 = static_cast<std::size_t>(D[2]);
        nc = hx * d1 * d2;
        row = 2 * hx;
        plane = static_cast<std::size_t>(L[1]) * static_cast<std::size_t>(L[2]);
    }
    //! Offset of grid voxel (i, j, k) in the compact in-place real layout.
    std::size_t real_index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k - lo[2]) * d1 + static_cast<std::size_t>(j - lo[1])) * row +
               static_cast<std::size_t>(i - lo[0]);
    }
    //! Extents of the octant of kernel component a: offsets 1..M−1 along a, 0..M along the others.
    std::array<int, 3> octant(int a) const {
        std::array<int, 3> n{};
        for (int b = 0; b < 3; ++b) n[static_cast<std::size_t>(b)] = M[static_cast<std::size_t>(b)] + (b == a ? -1 : 1);
        return n;
    }
    //! Maps full-DFT frequency k along axis b to the octant of component a by the symmetry of the
    //! axis; false where the odd axis's transform is zero.
    bool octant_index(int a, int b, int k, std::size_t& index, double& sign) const {
        const auto ub = static_cast<std::size_t>(b);
        sign = 1.0;
        if (b != a) {
            index = static_cast<std::size_t>(k <= M[ub] ? k : L[ub] - k);
            return true;
        }
        if (k == 0 || k == M[ub]) return false;
        if (k < M[ub]) {
            index = static_cast<std::size_t>(k - 1);
        } else {
            index = static_cast<std::size_t>(L[ub] - k - 1);
            sign = -1.0;
        }
        return true;
    }
};

std::size_t octant_size(const std::array<int, 3>& n) {
    return static_cast<std::size_t>(n[0]) * static_cast<std::size_t>(n[1]) * static_cast<std::size_t>(n[2]);
}

// The octant of K_a in place, DST-I along a and DCT-I along the others, stored with x slowest
// and y fastest ([x][z][y]): an x-frequency plane reads one contiguous slab of it.
void kernel_transform(double* kernel, const std::array<int, 3>& n, int a, int m, int threads) {
    const auto n1 = static_cast<std::size_t>(n[1]), n2 = static_cast<std::size_t>(n[2]);
    tbb::parallel_for(0, n[0], [&](int ix) {
        for (int iz = 0; iz < n[2]; ++iz)
            for (int iy = 0; iy < n[1]; ++iy) {
                const std::array<int, 3> idx = {ix, iy, iz};
                double d[3];
                for (int b = 0; b < 3; ++b) d[b] = idx[static_cast<std::size_t>(b)] + (b == a ? 1 : 0);
                const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                double rm = r;  // r^(m+1) by m multiplications (std::pow was a tenth of the field)
                for (int e = 0; e < m; ++e) rm *= r;
                kernel[(static_cast<std::size_t>(ix) * n2 + static_cast<std::size_t>(iz)) * n1 +
                       static_cast<std::size_t>(iy)] = d[a] / rm;
            }
    });
    std::array<fftw_r2r_kind, 3> kind{};
    for (int b = 0; b < 3; ++b) kind[static_cast<std::size_t>(b)] = b == a ? FFTW_RODFT00 : FFTW_REDFT00;
    const PlanCache::Plan r2r = PlanCache::instance().get({0, a, n[0], n[1], n[2], 0, 0, 0, threads}, threads, [&] {
        return fftw_plan_r2r_3d(n[0], n[2], n[1], kernel, kernel, kind[0], kind[2], kind[1], FFTW_ESTIMATE);
    });
    fftw_execute_r2r(r2r.get(), kernel, kernel);
}

// Where each frequency along one axis reads the octant: its index and sign, sign 0 where the odd
// axis's transform is zero.
struct AxisMap {
    std::vector<std::size_t> index;
    std::vector<double> sign;
    AxisMap(const FftLayout& f, int a, int b, int count) : index(static_cast<std::size_t>(count)), sign(index.size()) {
        for (int k = 0; k < count; ++k) {
            const auto uk = static_cast<std::size_t>(k);
            if (!f.octant_index(a, b, k, index[uk], sign[uk])) {
                index[uk] = 0;
                sign[uk] = 0.0;
            }
        }
    }
};

// One force component's kernel spectrum: the transformed octant and the axes' maps into it.
struct KernelSpectrum {
    std::array<int, 3> n{};
    TransformBuffer<double> octant;
    AxisMap mx, my, mz;

    KernelSpectrum(const FftLayout& f, int a, int m, int threads)
        : n(f.octant(a)),
          octant(transform_buffer<double>(octant_size(n))),
          mx(f, a, 0, static_cast<int>(f.hx)),
          my(f, a, 1, f.L[1]),
          mz(f, a, 2, f.L[2]) {
        kernel_transform(octant.get(), n, a, m, threads);
    }
    //! product = spectrum times K̂_a = −i · sign · R[index] on the plane of x-frequency kx; false
    //! (nothing written) where the plane's kernel is zero.
    bool multiply(const FftLayout& f, std::size_t kx, const fftw_complex* spectrum, fftw_complex* product) const {
        const double sx = mx.sign[kx];
        if (sx == 0.0) return false;
        const auto n1 = static_cast<std::size_t>(n[1]), n2 = static_cast<std::size_t>(n[2]);
        const auto l1 = static_cast<std::size_t>(f.L[1]), l2 = static_cast<std::size_t>(f.L[2]);
        const double* slab = octant.get() + mx.index[kx] * n2 * n1;
        for (std::size_t kz = 0; kz < l2; ++kz) {
            const double sxz = sx * mz.sign[kz];
            const double* line = slab + mz.index[kz] * n1;
            const std::size_t c0 = kz * l1;
            for (std::size_t ky = 0; ky < l1; ++ky) {
                const double v = sxz * my.sign[ky] * line[my.index[ky]];
                // (re + i·im) · (−i·v) = v·im − i·v·re
                product[c0 + ky][0] = v * spectrum[c0 + ky][1];
                product[c0 + ky][1] = -v * spectrum[c0 + ky][0];
            }
        }
        return true;
    }
};

// The padded transforms as three passes of 1-D transforms, one axis each, pruned to the lines
// that carry data: the charges fill only the first D of each L ≥ 2D along every axis, and the
// targets read only the first D. So the forward x-pass runs on the D1·D2 lines that hold charges
// and the y-pass on the D2 columns of a plane that hold them; the inverse y-pass and x-pass only
// on the lines whose outputs are read. A pass costs its line count times its length: 1/4 + 1/2 +
// 1 of a full 3-D transform's three passes. Only the x-passes mix x-frequencies: they run on
// the compact arrays, threaded by FFTW over their lines; the y- and z-passes run on one
// x-frequency plane at a time, each plane on one thread.
struct XPasses {
    PlanCache::Plan forward, inverse;

    XPasses(const FftLayout& f, fftw_complex* compact, int threads) {
        const auto hx = static_cast<int>(f.hx), row = static_cast<int>(f.row), d1 = static_cast<int>(f.d1);
        auto* real = reinterpret_cast<double*>(compact);
        auto key = [&](long pass) {
            return PlanCache::Key{pass, 0, f.L[0], f.L[1], f.L[2], f.D[0], f.D[1], f.D[2], threads};
        };
        const fftw_iodim lx{f.L[0], 1, 1};
        // Real rows are `row` apart, complex ones hx.
        forward = PlanCache::instance().get(key(1), threads, [&] {
            const std::array<fftw_iodim, 2> rows{{{f.D[1], row, hx}, {f.D[2], row * d1, hx * d1}}};
            return fftw_plan_guru_dft_r2c(1, &lx, 2, rows.data(), real, compact, FFTW_ESTIMATE);
        });
        inverse = PlanCache::instance().get(key(2), threads, [&] {
            const std::array<fftw_iodim, 2> rows{{{f.D[1], hx, row}, {f.D[2], hx * d1, row * d1}}};
            return fftw_plan_guru_dft_c2r(1, &lx, 2, rows.data(), compact, real, FFTW_ESTIMATE);
        });
    }
    void execute_forward(fftw_complex* compact) const {
        fftw_execute_dft_r2c(forward.get(), reinterpret_cast<double*>(compact), compact);
    }
    void execute_inverse(fftw_complex* compact) const {
        fftw_execute_dft_c2r(inverse.get(), compact, reinterpret_cast<double*>(compact));
    }
};

// The y- and z-passes of one x-frequency plane, stored [z][y]: y columns contiguous, z lines L1
// apart. Single-threaded plans; each thread runs them on its own plane.
struct PlanePasses {
    PlanCache::Plan y, z;
    int sign = FFTW_FORWARD;

    PlanePasses(const FftLayout& f, fftw_complex* plane, int direction) : sign(direction) {
        const int l1 = f.L[1], l2 = f.L[2];
        auto key = [&](long pass) {
            return PlanCache::Key{pass, sign, f.L[0], f.L[1], f.L[2], f.D[0], f.D[1], f.D[2], 1};
        };
        // y: the D2 columns that hold data; z: every y.
        y = PlanCache::instance().get(key(3), 1, [&] {
            const fftw_iodim len{l1, 1, 1}, many{f.D[2], l1, l1};
            return fftw_plan_guru_dft(1, &len, 1, &many, plane, plane, sign, FFTW_ESTIMATE);
        });
        z = PlanCache::instance().get(key(4), 1, [&] {
            const fftw_iodim len{l2, l1, l1}, many{l1, 1, 1};
            return fftw_plan_guru_dft(1, &len, 1, &many, plane, plane, sign, FFTW_ESTIMATE);
        });
    }
    //! Forward: y then z; inverse: z then y.
    void execute(fftw_complex* plane) const {
        for (const auto* p : sign == FFTW_FORWARD ? std::array{&y, &z} : std::array{&z, &y})
            fftw_execute_dft(p->get(), plane, plane);
    }
};

// x-frequencies a plane task takes: four complex values fill a 64-byte cache line of the compact
// arrays, so the task's gather and scatter read and write whole lines.
constexpr std::size_t kPlaneBlock = 4;

// One thread's plane buffers: the block's input and three outputs (compact, [b][z][y]), one
// spectrum plane and one product plane.
struct PlaneScratch {
    TransformBuffer<fftw_complex> block, spectrum, product;
    explicit PlaneScratch(const FftLayout& f)
        : block(transform_buffer<fftw_complex>(4 * kPlaneBlock * f.d1 * f.d2)),
          spectrum(transform_buffer<fftw_complex>(f.plane)),
          product(transform_buffer<fftw_complex>(f.plane)) {}
    static std::size_t bytes(const FftLayout& f) {
        return (4 * kPlaneBlock * f.d1 * f.d2 + 2 * f.plane) * sizeof(fftw_complex);
    }
};

// The y- and z-passes, the three products and their inverse z- and y-passes for the
// x-frequencies [k0, k0 + count): reads each one's D1 × D2 values from `compact[0]`, writes the
// three components' to compact[0], [1], [2] (compact[0]'s values of this block are read first).
void transform_planes(const FftLayout& f, std::size_t k0, std::size_t count, const std::vector<KernelSpectrum>& kernels,
                      const PlanePasses& forward, const PlanePasses& inverse,
                      const std::array<fftw_complex*, 3>& compact, PlaneScratch& s) {
    const std::size_t d1 = f.d1, d2 = f.d2, l1 = static_cast<std::size_t>(f.L[1]), lines = d1 * d2;
    auto block = [&](std::size_t part, std::size_t b) { return s.block.get() + (part * kPlaneBlock + b) * lines; };
    for (std::size_t line = 0; line < lines; ++line)
        for (std::size_t b = 0; b < count; ++b) {
            block(0, b)[line][0] = compact[0][line * f.hx + k0 + b][0];
            block(0, b)[line][1] = compact[0][line * f.hx + k0 + b][1];
        }
    fftw_complex* spectrum = s.spectrum.get();
    fftw_complex* product = s.product.get();
    for (std::size_t b = 0; b < count; ++b) {
        // The plane zero-padded: D1 values of each of the first D2 columns.
        std::fill_n(&spectrum[0][0], 2 * f.plane, 0.0);
        for (std::size_t z = 0; z < d2; ++z) std::copy_n(&block(0, b)[z * d1][0], 2 * d1, &spectrum[z * l1][0]);
        forward.execute(spectrum);
        for (std::size_t a = 0; a < 3; ++a) {
            fftw_complex* out = block(1 + a, b);
            if (!kernels[a].multiply(f, k0 + b, spectrum, product)) {
                std::fill_n(&out[0][0], 2 * lines, 0.0);  // the component's kernel is zero on this plane
                continue;
            }
            inverse.execute(product);
            for (std::size_t z = 0; z < d2; ++z) std::copy_n(&product[z * l1][0], 2 * d1, &out[z * d1][0]);
        }
    }
    for (std::size_t a = 0; a < 3; ++a)
        for (std::size_t line = 0; line < lines; ++line)
            for (std::size_t b = 0; b < count; ++b) {
                compact[a][line * f.hx + k0 + b][0] = block(1 + a, b)[line][0];
                compact[a][line * f.hx + k0 + b][1] = block(1 + a, b)[line][1];
            }
}

// The force is the circular convolution of the charge indicator with K(d) = d / |d|^(m+1) on a
// grid padded to at least twice each dimension, so no wrapped term reaches a target. Component
// a of K is odd along axis a and even along the others, so its DFT is −i times a real
// separable DST-I/DCT-I transform of one octant: three small r2r transforms replace three
// full-size kernel FFTs. What remains is one r2c of the charges and one c2r per component, run
// plane by plane between the x-passes, so that no array of the padded grid's full size is held:
// the compact charges' spectrum (its x-pass) becomes the first component's output as each plane
// is read, beside two more compact outputs and the three octants.
std::vector<Eigen::Vector3d> fft_sum(const GridGeometry& g, const std::vector<std::size_t>& targets,
                                     const std::vector<std::array<int, 3>>& charges, int m, Progress& progress,
                                     std::size_t& working_bytes) {
    fftw_threads_once();
    const FftLayout f(g, charges);
    const int threads = tbb::this_task_arena::max_concurrency();
    std::array<TransformBuffer<fftw_complex>, 3> compact;
    compact[0] = transform_buffer<fftw_complex>(f.nc);
    const XPasses x(f, compact[0].get(), threads);

    {  // Charge indicator, zero-padded, in the compact in-place real layout.
        auto* real = reinterpret_cast<double*>(compact[0].get());
        // Zeroed by z-planes in parallel: the first touch of each page is the costly part.
        const std::size_t slab = f.row * f.d1;
        tbb::parallel_for(std::size_t{0}, f.d2, [&](std::size_t z) { std::fill_n(real + z * slab, slab, 0.0); });
        for (const auto& c : charges) real[f.real_index(c[0], c[1], c[2])] = 1.0;
        x.execute_forward(compact[0].get());
    }
    std::vector<KernelSpectrum> kernels;
    kernels.reserve(3);
    for (int a = 0; a < 3; ++a) kernels.emplace_back(f, a, m, threads);
    progress.advance();

    compact[1] = transform_buffer<fftw_complex>(f.nc);
    compact[2] = transform_buffer<fftw_complex>(f.nc);
    tbb::enumerable_thread_specific<PlaneScratch> scratch([&] { return PlaneScratch(f); });
    const PlanePasses forward(f, scratch.local().spectrum.get(), FFTW_FORWARD);
    const PlanePasses inverse(f, scratch.local().product.get(), FFTW_BACKWARD);
    const std::array<fftw_complex*, 3> outputs{compact[0].get(), compact[1].get(), compact[2].get()};
    const std::size_t blocks = (f.hx + kPlaneBlock - 1) / kPlaneBlock;
    tbb::parallel_for(std::size_t{0}, blocks, [&](std::size_t block) {
        const std::size_t k0 = block * kPlaneBlock;
        transform_planes(f, k0, std::min(kPlaneBlock, f.hx - k0), kernels, forward, inverse, outputs, scratch.local());
    });
    std::size_t kernel_bytes = 0;
    for (const auto& k : kernels) kernel_bytes += octant_size(k.n) * sizeof(double);
    working_bytes = 3 * f.nc * sizeof(fftw_complex) + kernel_bytes + scratch.size() * PlaneScratch::bytes(f);
    kernels.clear();
    scratch.clear();
    progress.advance();

    std::vector<Eigen::Vector3d> raw(targets.size(), Eigen::Vector3d::Zero());
    const double norm = 1.0 / (static_cast<double>(f.L[0]) * f.L[1] * f.L[2]);
    for (std::size_t a = 0; a < 3; ++a) {
        x.execute_inverse(compact[a].get());
        const auto* real = reinterpret_cast<const double*>(compact[a].get());
        tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t t) {
            const auto [i, j, k] = g.coords(targets[t]);
            raw[t][a] = real[f.real_index(i, j, k)] * norm;
        });
        compact[a].reset();
        progress.advance();
    }
    return raw;
}

// Grows the object by one layer of face neighbours.
std::vector<std::uint8_t> grow_layer(const GridGeometry& g, const std::vector<std::uint8_t>& grown) {
    std::vector<std::uint8_t> next = grown;
    tbb::parallel_for(0, g.dims[2], [&](int k) {
        for (int j = 0; j < g.dims[1]; ++j)
            for (int i = 0; i < g.dims[0]; ++i) {
                const std::size_t v = g.index(i, j, k);
                if (grown[v]) continue;
                next[v] = std::ranges::any_of(kFaceNeighbours, [&](const auto& f) {
                    const int a = i + f[0], b = j + f[1], c = k + f[2];
                    return g.contains(a, b, c) && grown[g.index(a, b, c)] != 0;
                });
            }
    });
    return next;
}

}  // namespace

std::vector<std::array<int, 3>> charge_voxels(const InteriorMask& mask, int layers) {
    const GridGeometry& g = mask.geom;
    std::vector<std::uint8_t> grown = mask.inside;
    for (int l = 0; l < layers; ++l) grown = grow_layer(g, grown);
    // The charges: voxels of the grown object with a face neighbour outside it.
    std::vector<std::array<int, 3>> charges;
    for (std::size_t v = 0; v < g.size(); ++v) {
        if (!grown[v]) continue;
        const auto ijk = g.coords(v);
        const bool on_boundary = std::ranges::any_of(kFaceNeighbours, [&](const auto& f) {
            const int a = ijk[0] + f[0], b = ijk[1] + f[1], c = ijk[2] + f[2];
            SKELSEG_ASSERT(g.contains(a, b, c), "the grown object touches the grid border (padding too small)");
            return grown[g.index(a, b, c)] == 0;
        });
        if (on_boundary) charges.push_back(ijk);
    }
    return charges;
}

FieldMethod auto_field_method(const GridGeometry& geom, std::size_t interior,
                              const std::vector<std::array<int, 3>>& charges) {
    if (charges.empty()) return FieldMethod::Direct;
    const FftLayout f(geom, charges);
    const double transform = static_cast<double>(f.L[0]) * f.L[1] * f.L[2];
    return static_cast<double>(interior) * static_cast<double>(charges.size()) < 64.0 * transform ? FieldMethod::Direct
                                                                                                  : FieldMethod::Fft;
}

std::array<int, 3> fft_lengths(const GridGeometry& geom) {
    std::array<int, 3> L{};
    for (std::size_t a = 0; a < 3; ++a) {
        int n = 2 * geom.dims[a];
        while (n % 2 != 0 || !smooth(n)) ++n;
        L[a] = n;
    }
    return L;
}

std::size_t field_memory_estimate(const GridGeometry& geom, std::size_t interior_voxels, FieldMethod method) {
    std::size_t bytes =
        geom.size() * (sizeof(Eigen::Vector3f) + sizeof(float) + 1) + interior_voxels * sizeof(Eigen::Vector3d);
    if (method != FieldMethod::Direct) {
        const auto L = fft_lengths(geom);
        const std::size_t hx = static_cast<std::size_t>(L[0] / 2) + 1;
        const auto d1 = static_cast<std::size_t>(geom.dims[1]), d2 = static_cast<std::size_t>(geom.dims[2]);
        bytes += 3 * hx * d1 * d2 * sizeof(fftw_complex);
        bytes +=
            3 * hx * static_cast<std::size_t>(L[1] / 2 + 1) * static_cast<std::size_t>(L[2] / 2 + 1) * sizeof(double);
    }
    return bytes;
}

void check_field_memory(const GridGeometry& g, std::size_t interior_voxels, const FieldOptions& o) {
    const double estimate_gb = static_cast<double>(field_memory_estimate(g, interior_voxels, o.method)) / (1 << 30);
    if (estimate_gb > o.max_memory_gb)
        throw ConfigError(fmt::format(
            "the {} field on a {}x{}x{} grid needs an estimated {:.2f} GB, above field.max_memory_gb = {}: lower "
            "voxel.resolution or raise field.max_memory_gb",
            to_string(o.method), g.dims[0], g.dims[1], g.dims[2], estimate_gb, o.max_memory_gb));
}

namespace {

// Unit forces from the raw sums. A force below the round-off floor of the sum has no direction
// (the voxel is critical to machine precision, e.g. on a symmetry centre): it stays zero rather
// than noise. The FFT's round-off is relative to the largest force in the grid, so the floor is too.
void normalize_forces(const std::vector<Eigen::Vector3d>& raw, const std::vector<std::size_t>& targets,
                      ForceField& field) {
    double largest = 0.0;
    for (const auto& f : raw) largest = std::max(largest, f.norm());
    field.zero_force_floor = 1e-10 * largest;
    field.force.assign(field.geom.size(), Eigen::Vector3f::Zero());
    tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t n) {
        Eigen::Vector3d f = raw[n];
        for (int a = 0; a < 3; ++a)
            if (std::abs(f[a]) <= field.zero_force_floor) f[a] = 0.0;
        const double len = f.norm();
        if (len > field.zero_force_floor) field.force[targets[n]] = (f / len).cast<float>();
    });
    for (std::size_t n = 0; n < targets.size(); ++n) field.zero_force_voxels += field.force[targets[n]].isZero();
}

// Boundary-layer voxels (an outside face neighbour) take the normalized mean of their interior,
// non-boundary 26-neighbours.
void smooth_boundary_layer(const InteriorMask& mask, const std::vector<std::size_t>& targets, ForceField& field) {
    const GridGeometry& g = mask.geom;
    std::vector<std::uint8_t> boundary(g.size(), 0);
    tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t n) {
        const auto [i, j, k] = g.coords(targets[n]);
        boundary[targets[n]] = std::ranges::any_of(kFaceNeighbours, [&, i = i, j = j, k = k](const auto& f) {
            return !mask.at(i + f[0], j + f[1], k + f[2]);
        });
    });
    for (std::size_t v : targets) field.boundary_layer_voxels += boundary[v];
    std::vector<Eigen::Vector3f> smoothed = field.force;
    tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t n) {
        const std::size_t v = targets[n];
        if (!boundary[v]) return;
        const auto [i, j, k] = g.coords(v);
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for (const auto& d : kAllNeighbours) {
            if (!mask.at(i + d[0], j + d[1], k + d[2])) continue;
            const std::size_t w = g.index(i + d[0], j + d[1], k + d[2]);
            if (!boundary[w]) sum += field.force[w].cast<double>();
        }
        if (sum.norm() > 0) smoothed[v] = (sum / sum.norm()).cast<float>();
    });
    field.force.swap(smoothed);
}

// Divergence: central differences of the unit field sampled at half-voxel offsets (trilinear:
// the mean of the voxel and its neighbour; the voxel itself past the object).
void add_divergence(const InteriorMask& mask, const std::vector<std::size_t>& targets, ForceField& field) {
    const GridGeometry& g = mask.geom;
    field.divergence.assign(g.size(), 0.0f);
    tbb::parallel_for(std::size_t{0}, targets.size(), [&](std::size_t n) {
        const std::size_t v = targets[n];
        const auto [i, j, k] = g.coords(v);
        const std::array<int, 3> c = {i, j, k};
        double div = 0.0;
        for (int a = 0; a < 3; ++a) {
            std::array<int, 3> lo = c, hi = c;
            lo[static_cast<std::size_t>(a)] -= 1;
            hi[static_cast<std::size_t>(a)] += 1;
            const double here = field.force[v][a];
            const double plus = mask.at(hi[0], hi[1], hi[2]) ? field.force[g.index(hi[0], hi[1], hi[2])][a] : here;
            const double minus = mask.at(lo[0], lo[1], lo[2]) ? field.force[g.index(lo[0], lo[1], lo[2])][a] : here;
            div += 0.5 * (here + plus) - 0.5 * (here + minus);
        }
        field.divergence[v] = static_cast<float>(div);
    });
}

}  // namespace

ForceField compute_field(const InteriorMask& mask, const FieldOptions& o) {
    o.validate();
    if (mask.count == 0) throw InputError("cannot compute a field on an empty interior");
    const GridGeometry& g = mask.geom;
    ForceField field;
    field.geom = g;
    field.interior = mask.inside;
    const std::vector<std::size_t> targets = interior_list(mask);
    field.interior_voxels = targets.size();
    check_field_memory(g, targets.size(), o);

    auto t = Clock::now();
    const auto charges = charge_voxels(mask, o.charge_layers);
    field.charge_voxels = charges.size();
    field.seconds_charges = seconds_since(t);
    field.method = o.method == FieldMethod::Auto ? auto_field_method(g, targets.size(), charges) : o.method;

    t = Clock::now();
    std::vector<Eigen::Vector3d> raw;
    if (field.method == FieldMethod::Direct) {
        Progress progress("field (direct)", targets.size());
        raw = direct_sum(g, targets, charges, o.order, progress);
        field.working_bytes = charges.size() * 3 * sizeof(double);
    } else {
        Progress progress("field (fft)", 5);
        raw = fft_sum(g, targets, charges, o.order, progress, field.working_bytes);
    }
    field.seconds_sum = seconds_since(t);

    t = Clock::now();
    normalize_forces(raw, targets, field);
    smooth_boundary_layer(mask, targets, field);
    add_divergence(mask, targets, field);
    field.seconds_post = seconds_since(t);
    return field;
}

const OptionKeys<FieldOptions>& field_keys() {
    using O = FieldOptions;
    static const auto keys =
        OptionKeys<O>()
            .number("charges.layers", &O::charge_layers, 0, 8,
                    "voxel layers the object grows by before the charges are placed on its boundary")
            .number("field.order", &O::order, 1, 12, "m: each charge contributes magnitude 1/r^m (useful range 4-9)")
            .choice("field.method", &O::method,
                    {{"auto", FieldMethod::Auto}, {"fft", FieldMethod::Fft}, {"direct", FieldMethod::Direct}},
                    "auto: direct on small grids, fft on the rest; fft: exact full sum as an FFT convolution; "
                    "direct: the O(interior x charges) reference sum")
            .number("field.max_memory_gb", &O::max_memory_gb, 0.01, 4096.0,
                    "refuse a grid whose estimated peak memory exceeds this")
            .machine();
    return keys;
}

ConfigSchema field_schema() {
    return field_keys().schema();
}
void FieldOptions::validate() const {
    field_keys().validate(*this);
}
const ConfigSchema& volume_schema() {
    static const ConfigSchema schema = [] {
        ConfigSchema s = voxel_schema();
        s.merge(field_schema());
        return s;
    }();
    return schema;
}

VoxelizeOptions volume_voxelize_options(const Config& config) {
    return voxelize_options(config, field_options(config).charge_layers);
}

VoxelizeResult voxelize_for_field(const TriangleSoup& soup, const Config& config) {
    const VoxelizeOptions options = volume_voxelize_options(config);
    const GridGeometry grid = voxel_grid(soup, options);
    check_field_memory(grid, grid.size(), field_options(config));
    return voxelize(soup, options);
}

FieldOptions field_options(const Config& c) {
    return field_keys().read(c);
}

const char* to_string(FieldMethod method) {
    switch (method) {
        case FieldMethod::Auto:
            return "auto";
        case FieldMethod::Direct:
            return "direct";
        case FieldMethod::Fft:
            return "fft";
    }
    return "?";
}

double angle_degrees(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    const double na = a.norm(), nb = b.norm();
    if (na == 0 || nb == 0) return 0.0;
    const double c = std::clamp(static_cast<double>(a.dot(b)) / (na * nb), -1.0, 1.0);
    return std::acos(c) * 180.0 / 3.14159265358979323846;
}

}  // namespace skelseg
