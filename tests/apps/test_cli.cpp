// The command line as a user meets it: exit codes, one-line errors, files written.

#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "graphcut/binary_cut.hpp"
#include "pipeline/segment_options.hpp"
#include "runners/demo.hpp"
#include "runners/duo_spheres_study.hpp"
#include "skeleton/skeleton.hpp"
#include "test_support.hpp"
#include "voxel/field.hpp"
#include "voxel/shapes.hpp"
#include "voxel/voxelize.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

using skelseg::test::read_file;
using skelseg::test::TempDir;
using skelseg::test::write_file;

namespace {

struct CliRun {
    int code = -1;
    std::string out;
    std::string err;
};

CliRun run(const TempDir& dir, const std::string& args) {
    const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
    const std::string cmd =
        std::string(SKELSEG_BIN) + " " + args + " >" + out.string() + " 2>" + err.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read_file(out);
    r.err = read_file(err);
    return r;
}

std::size_t lines(const std::string& s) {
    return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

// A failure: non-zero exit, exactly one line on stderr that contains `what`.
void expect_one_line_error(const CliRun& r, const std::string& what, int code = 1) {
    EXPECT_EQ(r.code, code) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("skelseg: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

}  // namespace

TEST(Cli, ShapeWritesMeshLabelsAndResolvedConfig) {
    TempDir dir;
    const CliRun r = run(dir, "shape dumbbell --set resolution=40 --set length=5 -o " + (dir / "d.off").string() +
                                  " --labels " + (dir / "d.seg").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto mesh = skelseg::load_mesh(dir / "d.off");
    const auto labels = skelseg::read_seg(dir / "d.seg", mesh.mesh.n_faces());
    EXPECT_EQ(skelseg::count_labels(labels), 3u);
    const std::string config = read_file(dir / "d.config.toml");
    EXPECT_NE(config.find("length = 5"), std::string::npos) << config;
    EXPECT_NE(config.find("resolution = 40"), std::string::npos) << config;
    EXPECT_NE(config.find("bar_radius = 0.35"), std::string::npos) << config;
}

TEST(Cli, InfoReportsTopologyAsJson) {
    TempDir dir;
    ASSERT_EQ(run(dir, "shape double-torus --set resolution=40 -o " + (dir / "t.ply").string()).code, 0);
    const CliRun r = run(dir, "info --json " + (dir / "t.ply").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["connected_components"], 1);
    EXPECT_EQ(j["components"][0]["genus"], 2);
    EXPECT_EQ(j["closed"], true);
    const CliRun text = run(dir, "info " + (dir / "t.ply").string());
    EXPECT_NE(text.out.find("closed, genus 2"), std::string::npos) << text.out;
}

// Three boxes, two overlapping and one apart: `info` says which pieces share a volume.
TEST(Cli, InfoSaysWhichPiecesOverlapIntoOneVolume) {
    TempDir dir;
    std::string off = "OFF\n24 36 0\n";
    const double boxes[3][6] = {{0, 0, 0, 4, 2, 2}, {3, 0.5, 0.5, 6, 1.5, 1.5}, {8, 0, 0, 10, 2, 2}};
    for (const auto& b : boxes)
        for (int c = 0; c < 8; ++c)
            off += fmt::format("{} {} {}\n", c & 1 ? b[3] : b[0], c & 2 ? b[4] : b[1], c & 4 ? b[5] : b[2]);
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (int k = 0; k < 3; ++k)
        for (const auto& q : quads)
            off += fmt::format("3 {} {} {}\n3 {} {} {}\n", 8 * k + q[0], 8 * k + q[1], 8 * k + q[2], 8 * k + q[0],
                               8 * k + q[2], 8 * k + q[3]);
    write_file(dir / "boxes.off", off);
    const CliRun r = run(dir, "info --json " + (dir / "boxes.off").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_TRUE(j.contains("volumes"));
    ASSERT_EQ(j["volumes"].size(), 2u);
    EXPECT_EQ(j["volumes"][0], nlohmann::json::array({12, 12}));
    EXPECT_EQ(j["volumes"][1], nlohmann::json::array({12}));
    const CliRun text = run(dir, "info " + (dir / "boxes.off").string());
    EXPECT_NE(text.out.find("2 pieces (12, 12 faces)"), std::string::npos) << text.out;
}

// Inputs that cannot make a volume, and outputs that cannot be written, fail before any work with
// one line and exit 1 (issue "Reliability": they were `ok` with one part, or internal errors).
TEST(Cli, NoVolumeAndBadOutputPathsAreOneLineErrors) {
    TempDir dir;
    write_file(dir / "flat.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
    expect_one_line_error(run(dir, "segment " + (dir / "flat.off").string() + " -o " + (dir / "f").string()),
                          "the mesh is flat (no extent along z)");
    write_file(dir / "tiny.off",
               "OFF\n4 4 0\n0 0 0\n1e-30 0 0\n0 1e-30 0\n0 0 1e-30\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    expect_one_line_error(run(dir, "segment " + (dir / "tiny.off").string() + " -o " + (dir / "t").string()),
                          "out of the range a voxel grid can hold");
    // A closed surface round no volume: one triangle and its reverse, a vertex off its plane
    // (so the mesh is not flat).
    write_file(dir / "doubled.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2 1\n");
    expect_one_line_error(run(dir, "segment " + (dir / "doubled.off").string() + " -o " + (dir / "d/e").string()),
                          "the mesh encloses no volume");
    // Nothing was written for the refused inputs, not even their output folders.
    for (const char* out : {"f", "t", "d"}) EXPECT_FALSE(std::filesystem::exists(dir / out)) << out;
    write_file(dir / "parent-file", "x\n");
    expect_one_line_error(
        run(dir, "segment " + (dir / "doubled.off").string() + " -o " + (dir / "parent-file/out").string()),
        "is a file, not a folder");
    ASSERT_EQ(run(dir, "shape star --set resolution=32 -o " + (dir / "star.off").string()).code, 0);
    write_file(dir / "taken", "a file\n");
    expect_one_line_error(run(dir, "segment " + (dir / "star.off").string() + " -o " + (dir / "taken").string()),
                          "a file is there; the output is a folder");
    EXPECT_EQ(read_file(dir / "taken"), "a file\n");
    expect_one_line_error(run(dir, "voxelize " + (dir / "star.off").string() + " -o " + dir.path().string()),
                          "a folder is there; the output is a file");
}

// A control character in a malformed file does not reach the terminal raw.
TEST(Cli, ErrorsEscapeWhatTheFileHeld) {
    TempDir dir;
    write_file(dir / "c.off", "OFF\n3 1 0\n0 0 0\n1 0 \x1b[2J\n0 1 0\n3 0 1 2\n");
    const CliRun r = run(dir, "info " + (dir / "c.off").string());
    expect_one_line_error(r, "\\x1b");
    EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
}

TEST(Cli, SameOutputAtAnyThreadCount) {
    TempDir dir;
    ASSERT_EQ(run(dir, "--threads 1 shape quadruped --set perturb=0.05 -o " + (dir / "a.ply").string() + " --labels " +
                           (dir / "a.seg").string())
                  .code,
              0);
    ASSERT_EQ(run(dir, "--threads 2 shape quadruped --set perturb=0.05 -o " + (dir / "b.ply").string() + " --labels " +
                           (dir / "b.seg").string())
                  .code,
              0);
    EXPECT_EQ(read_file(dir / "a.ply"), read_file(dir / "b.ply"));
    EXPECT_EQ(read_file(dir / "a.seg"), read_file(dir / "b.seg"));
}

// `segment` at one and two threads: the same labels, cuts, boundaries and profiles; `run` with one
// and two jobs: the same labels in every run folder and the same scores.
TEST(Cli, SegmentAndRunGiveTheSameOutputAtOneAndTwoThreads) {
    TempDir dir;
    const std::string mesh = (dir / "q.ply").string();
    ASSERT_EQ(run(dir, "shape quadruped --set perturb=0.05 -o " + mesh).code, 0);
    for (const char* threads : {"1", "2"}) {
        const CliRun r = run(dir, fmt::format("--threads {} segment {} --set cache.enable=false -o {}", threads, mesh,
                                              (dir / fmt::format("seg{}", threads)).string()));
        ASSERT_EQ(r.code, 0) << r.err;
    }
    for (const char* f : {"labels.seg", "segmented.ply", "cutting_points.csv", "boundaries.obj", "profiles.csv"})
        EXPECT_EQ(read_file(dir / "seg1" / f), read_file(dir / "seg2" / f)) << f;

    write_file(dir / "exp.toml",
               "[experiment]\nname = \"det\"\n\n[[inputs]]\nshape = \"dumbbell\"\n\n[[inputs]]\nshape = \"star\"\n\n"
               "[[inputs]]\nshape = \"bent-limb\"\n\n[voxel]\nresolution = 64\n\n[cache]\nenable = false\n");
    for (const char* jobs : {"1", "2"}) {
        const CliRun r = run(dir, fmt::format("--quiet run {} --jobs {} -o {}", (dir / "exp.toml").string(), jobs,
                                              (dir / fmt::format("run{}", jobs)).string()));
        ASSERT_EQ(r.code, 0) << r.err;
    }
    std::size_t runs = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir / "run1" / "runs")) {
        const auto other = dir / "run2" / "runs" / entry.path().filename();
        EXPECT_EQ(read_file(entry.path() / "labels.seg"), read_file(other / "labels.seg")) << entry.path();
        EXPECT_EQ(read_file(entry.path() / "cutting_points.csv"), read_file(other / "cutting_points.csv"));
        ++runs;
    }
    EXPECT_EQ(runs, 3u);
}

TEST(Cli, DemoRunsEveryShapeAndRecordsTheRun) {
    TempDir dir;
    const CliRun r = run(dir, "demo --set demo.resolution=40 --set voxel.resolution=40 -o " + (dir / "demo").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto summary = nlohmann::json::parse(read_file(dir / "demo/summary.json"));
    ASSERT_EQ(summary["shapes"].size(), skelseg::shape_names().size());  // every built-in shape
    for (const auto& s : summary["shapes"]) {
        EXPECT_TRUE(s["ok"].get<bool>()) << s.dump();
        EXPECT_EQ(s["parts_labelled"], s["parts_expected"]) << s.dump();
        EXPECT_EQ(s["genus"], s["genus_expected"]) << s.dump();
        const std::string name = s["shape"];
        // The glasses' frame is a voxel or less thick at 40³: a few voxels hold it (the thin
        // frame's own test chooses a finer grid).
        if (name != "glasses") {
            EXPECT_GT(s["interior_voxels"].get<int>(), 1000) << s.dump();
            EXPECT_GT(s["charge_voxels"].get<int>(), 100) << s.dump();
        }
        for (const char* f : {"mesh.ply", "labels.seg", "info.json", "shape.toml", "field.vdb"})
            EXPECT_TRUE(std::filesystem::exists(dir / "demo" / name / f)) << name << "/" << f;
    }
    EXPECT_NE(read_file(dir / "demo/config.toml").find("resolution = 40"), std::string::npos);
}

TEST(CliRejects, MissingMeshFile) {
    TempDir dir;
    expect_one_line_error(run(dir, "info /nonexistent/m.off"), "does not exist");
}

TEST(CliRejects, UnknownFormat) {
    TempDir dir;
    write_file(dir / "m.xyz", "x");
    expect_one_line_error(run(dir, "info " + (dir / "m.xyz").string()), "unknown mesh format '.xyz'");
    expect_one_line_error(run(dir, "shape torus -o " + (dir / "out.xyz").string()), "unknown mesh format '.xyz'");
}

TEST(CliRejects, EmptyMesh) {
    TempDir dir;
    write_file(dir / "e.off", "OFF\n0 0 0\n");
    expect_one_line_error(run(dir, "info " + (dir / "e.off").string()), "empty mesh");
}

TEST(CliRejects, NonFiniteCoordinate) {
    TempDir dir;
    write_file(dir / "n.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    expect_one_line_error(run(dir, "info " + (dir / "n.obj").string()), "non-finite coordinate");
}

TEST(CliRejects, FaceIndexOutOfRange) {
    TempDir dir;
    write_file(dir / "i.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n");
    expect_one_line_error(run(dir, "info " + (dir / "i.off").string()), "refers to vertex 9, but there are 3 vertices");
}

TEST(CliRejects, UnknownConfigKeyAndOutOfRangeValue) {
    TempDir dir;
    expect_one_line_error(run(dir, "shape torus --set radius=2 -o " + (dir / "t.off").string()),
                          "unknown config key 'radius'");
    expect_one_line_error(run(dir, "shape torus --set resolution=4 -o " + (dir / "t.off").string()),
                          "'resolution' = 4 is out of range: must be integer in [16, 512]");
    write_file(dir / "c.toml", "[demo]\nresolution = 100000\n");
    expect_one_line_error(run(dir, "demo --config " + (dir / "c.toml").string() + " -o " + (dir / "d").string()),
                          "'demo.resolution' = 100000 is out of range");
    EXPECT_FALSE(std::filesystem::exists(dir / "t.off")) << "nothing written on a rejected run";
}

TEST(CliRejects, UnknownShapeAndSubcommandAndBadOption) {
    TempDir dir;
    expect_one_line_error(run(dir, "shape cube -o " + (dir / "c.off").string()), "unknown shape 'cube'");
    expect_one_line_error(run(dir, "frobnicate"), "frobnicate", 2);
    expect_one_line_error(run(dir, "--threads 0 info x.off"), "--threads", 2);
    expect_one_line_error(run(dir, "shape torus"), "-o", 2);
}

TEST(Cli, HelpListsShapesAndTheirParameters) {
    TempDir dir;
    const CliRun r = run(dir, "shape --help");
    EXPECT_EQ(r.code, 0);
    for (const char* s :
         {"duo-spheres", "dumbbell", "double-torus", "quadruped", "overlap", "arms", "resolution", "seed"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
}

namespace {

// The defaults a command's --help prints, by key, from its parameter lines
// ("  key  help (default X; allowed)"); with `sections`, keyed "section/key" where a line
// without indentation ("name: ...") starts a section (`shape --help`'s shapes).
std::map<std::string, std::string> help_defaults(const std::string& help, bool sections = false) {
    std::map<std::string, std::string> out;
    std::istringstream in(help);
    std::string section;
    for (std::string line; std::getline(in, line);) {
        if (sections && !line.empty() && line[0] != ' ' && line.find(": ") != std::string::npos) {
            section = line.substr(0, line.find(": "));
            continue;
        }
        const auto at = line.rfind(" (default ");
        if (line.rfind("  ", 0) != 0 || line[2] == ' ' || line[2] == '-' || at == std::string::npos) continue;
        const std::string key = line.substr(2, line.find(' ', 2) - 2);
        const auto from = at + 10;
        const auto to = line.find("; ", from);
        if (to == std::string::npos) continue;
        std::string name = sections ? section + "/" : "";
        name += key;
        out[name] = line.substr(from, to - from);
    }
    return out;
}

// Every key of `schema` with the value a default-constructed options struct writes for it.
template <class Options>
std::map<std::string, std::string> struct_defaults(const skelseg::ConfigSchema& schema,
                                                   const std::vector<const skelseg::OptionKeys<Options>*>& keys,
                                                   const std::string& prefix = "") {
    skelseg::Config config(schema);
    for (const auto* k : keys) k->write(Options{}, config);
    std::map<std::string, std::string> out;
    for (const auto& p : schema.params()) out[prefix + p.key] = config.get_text(p.key);
    return out;
}

// A command's options whose keys come from several stages' structs.
struct Volume {
    skelseg::VoxelizeOptions voxel;
    skelseg::FieldOptions field;
    skelseg::SkeletonOptions skeleton;
};

}  // namespace

// Every default --help shows is the value of a default-constructed options struct's field: the
// help is not a second place where a default is written.
TEST(Cli, EveryDefaultInHelpIsTheOptionStructsOwn) {
    using namespace skelseg;
    TempDir dir;
    auto volume_keys = OptionKeys<Volume>().nest(&Volume::voxel, voxel_keys()).nest(&Volume::field, field_keys());
    const auto skeleton_command_keys = OptionKeys<Volume>(volume_keys).nest(&Volume::skeleton, skeleton_keys());
    const std::vector<std::pair<std::string, std::map<std::string, std::string>>> commands = {
        {"voxelize", struct_defaults<Volume>(volume_schema(), {&volume_keys})},
        {"field", struct_defaults<Volume>(volume_schema(), {&volume_keys})},
        {"skeleton", struct_defaults<Volume>(skeleton_command_schema(), {&skeleton_command_keys})},
        {"cut", struct_defaults<BinaryCutOptions>(cut_schema(), {&cut_keys()})},
        {"duo-spheres-study", struct_defaults<StudyOptions>(duo_spheres_study_schema(), {&duo_spheres_study_keys()})},
        {"segment", struct_defaults<SegmentOptions>(segment_schema(), {&segment_keys()})},
        {"demo", struct_defaults<DemoOptions>(demo_schema(), {&demo_keys()})},
    };
    for (const auto& [command, expected] : commands) {
        const CliRun r = run(dir, command + " --help");
        ASSERT_EQ(r.code, 0) << command;
        EXPECT_EQ(help_defaults(r.out), expected) << command;
    }

    // Each shape's keys, against its struct (ShapeParams' alternative) default-constructed.
    std::map<std::string, std::string> shapes;
    [&]<std::size_t... I>(std::index_sequence<I...>) {
        (
            [&] {
                const ShapeParams params{std::in_place_index<I>};
                const Config c = shape_config(params);
                for (const auto& p : c.schema().params()) {
                    std::string name = shape_name(params) + "/";
                    name += p.key;
                    shapes[name] = c.get_text(p.key);
                }
            }(),
            ...);
    }
    (std::make_index_sequence<std::variant_size_v<ShapeParams>>());
    const CliRun r = run(dir, "shape --help");
    ASSERT_EQ(r.code, 0);
    EXPECT_EQ(help_defaults(r.out, true), shapes);
    EXPECT_EQ(shapes.at("glasses/resolution"), "192");  // a shape's own resolution, not the common one
}

TEST(Cli, VoxelizeAndFieldWriteVdbAndPrintCounts) {
    TempDir dir;
    ASSERT_EQ(run(dir, "shape star --set resolution=40 -o " + (dir / "s.off").string()).code, 0);
    const CliRun v =
        run(dir, "voxelize " + (dir / "s.off").string() + " --set voxel.resolution=40 -o " + (dir / "s.vdb").string());
    ASSERT_EQ(v.code, 0) << v.err;
    EXPECT_NE(v.out.find("interior voxels"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("level-set"), std::string::npos) << v.out;
    EXPECT_TRUE(std::filesystem::exists(dir / "s.vdb"));
    EXPECT_NE(read_file(dir / "s.config.toml").find("resolution = 40"), std::string::npos);
    const CliRun f =
        run(dir, "field " + (dir / "s.off").string() + " --set voxel.resolution=40 --set field.method=direct -o " +
                     (dir / "f.vdb").string());
    ASSERT_EQ(f.code, 0) << f.err;
    EXPECT_NE(f.out.find("charge voxels"), std::string::npos) << f.out;
    EXPECT_NE(f.out.find("direct"), std::string::npos) << f.out;
    EXPECT_GT(std::filesystem::file_size(dir / "f.vdb"), std::filesystem::file_size(dir / "s.vdb"));
}

TEST(CliRejects, LeakingOpenMeshAndOversizedField) {
    TempDir dir;
    write_file(dir / "open.off",
               "OFF\n8 10 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n3 0 2 1\n3 0 3 2\n3 0 1 5\n"
               "3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n");
    expect_one_line_error(run(dir, "voxelize " + (dir / "open.off").string() + " --set voxel.fill_holes=false -o " +
                                       (dir / "o.vdb").string()),
                          "raise voxel.shell");
    expect_one_line_error(
        run(dir, "field " + (dir / "open.off").string() +
                     " --set voxel.resolution=400 --set field.max_memory_gb=0.5 -o " + (dir / "o.vdb").string()),
        "above field.max_memory_gb = 0.5");
    EXPECT_FALSE(std::filesystem::exists(dir / "o.vdb"));
    // segment refuses the grid from its size alone, before voxelizing, and writes nothing.
    ASSERT_EQ(run(dir, "shape star --set resolution=32 -o " + (dir / "star.off").string()).code, 0);
    expect_one_line_error(run(dir, "segment " + (dir / "star.off").string() + " --set voxel.resolution=1024 -o " +
                                       (dir / "seg").string()),
                          "above field.max_memory_gb = 8");
    EXPECT_FALSE(std::filesystem::exists(dir / "seg" / "report.json"));
}

TEST(Cli, CutSeparatesTheDuoSpheresWithRm) {
    TempDir dir;
    ASSERT_EQ(
        run(dir, "shape duo-spheres -o " + (dir / "d.ply").string() + " --labels " + (dir / "truth.seg").string()).code,
        0);
    // Terminals by position: the nearest vertices to the far poles.
    const CliRun r = run(dir, "cut " + (dir / "d.ply").string() + " --source=-1.2,0,0 --sink=2.7,0,0 --weight RM -o " +
                                  (dir / "cut").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto mesh = skelseg::load_mesh(dir / "d.ply");
    const auto labels = skelseg::read_seg(dir / "cut/labels.seg", mesh.mesh.n_faces());
    const auto truth = skelseg::read_seg(dir / "truth.seg", mesh.mesh.n_faces());
    std::size_t agree = 0;
    for (std::size_t f = 0; f < labels.size(); ++f) agree += labels[f] == truth[f];
    EXPECT_GT(static_cast<double>(agree) / static_cast<double>(labels.size()), 0.98);
    const auto report = nlohmann::json::parse(read_file(dir / "cut/report.json"));
    EXPECT_EQ(report["weight"], "RM");
    EXPECT_GT(report["cut_edges"].get<int>(), 50);
    EXPECT_EQ(report["sides"][0]["faces"].get<std::size_t>() + report["sides"][1]["faces"].get<std::size_t>(),
              labels.size());
    for (const char* f : {"segmented.ply", "cut_edges.csv", "cut_edges.obj", "config.toml"})
        EXPECT_TRUE(std::filesystem::exists(dir / "cut" / f)) << f;
}

TEST(CliRejects, BadCutTerminals) {
    TempDir dir;
    ASSERT_EQ(run(dir, "shape torus --set resolution=32 -o " + (dir / "t.off").string()).code, 0);
    const std::string mesh = (dir / "t.off").string(), out = " -o " + (dir / "c").string();
    expect_one_line_error(run(dir, "cut " + mesh + " --source 0 --sink 999999" + out), "vertex 999999 is out of range");
    expect_one_line_error(run(dir, "cut " + mesh + " --source 3 --sink 3" + out), "both a source and a sink");
    expect_one_line_error(run(dir, "cut " + mesh + " --source 1,2 --sink 3" + out), "neither an index nor a point");
    expect_one_line_error(run(dir, "cut " + mesh + " --source 0 --sink 5 --weight XY" + out), "must be one of M, RM");
}

TEST(Cli, DuoSpheresStudyWritesTable2) {
    TempDir dir;
    const CliRun r = run(
        dir, "duo-spheres-study --set study.variants=default --set study.random_pairs=3 -o " + (dir / "s").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const std::string md = read_file(dir / "s/table2.md");
    EXPECT_NE(md.find("| Reciprocal Melax | RM | ✓ | ✓ |"), std::string::npos) << md;
    const std::string csv = read_file(dir / "s/table2.csv");
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header + six weights
}

// Table 2's default column against the duo-spheres paper's marks: the same for M, RM, KL and LT;
// RKL (paper △, measured ×) and RLT (paper ×, measured △) differ, for the reasons
// experiments/duo_spheres/README.md gives. The committed tables are what the code produces.
TEST(Cli, Table2MatchesThePapersMarksButTheTwoDocumentedOnes) {
    TempDir dir;
    const std::filesystem::path exp = std::filesystem::path(SKELSEG_SOURCE_DIR) / "experiments/duo_spheres";
    const CliRun r =
        run(dir, "duo-spheres-study --config " + (exp / "study.toml").string() + " -o " + (dir / "s").string());
    ASSERT_EQ(r.code, 0) << r.err;
    const std::map<std::string, std::pair<std::string, std::string>> expected{
        {"M", {"×", "×"}},   {"RM", {"✓", "✓"}}, {"KL", {"×", "×"}},
        {"RKL", {"△", "×"}}, {"LT", {"×", "×"}}, {"RLT", {"×", "△"}}};  // weight: paper, measured
    std::istringstream csv(read_file(dir / "s/table2.csv"));
    std::string line;
    std::getline(csv, line);
    ASSERT_EQ(line.rfind("variant,weight,", 0), 0u) << line;
    std::size_t checked = 0;
    while (std::getline(csv, line)) {
        std::vector<std::string> cells;
        std::istringstream row(line);
        for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
        ASSERT_EQ(cells.size(), 13u) << line;
        if (cells[0] != "default") continue;
        const auto& [paper, measured] = expected.at(cells[1]);
        EXPECT_EQ(cells[12], paper) << cells[1];
        EXPECT_EQ(cells[11], measured) << cells[1];
        ++checked;
    }
    EXPECT_EQ(checked, 6u);
    EXPECT_EQ(read_file(dir / "s/table2.csv"), read_file(exp / "results/table2.csv"))
        << "regenerate with: skelseg duo-spheres-study --config experiments/duo_spheres/study.toml -o "
           "experiments/duo_spheres/results";
    EXPECT_EQ(read_file(dir / "s/table2.md"), read_file(exp / "results/table2.md"));
}

TEST(Cli, EvalScoresAgainstEachReferenceAndTheirMean) {
    TempDir dir;
    ASSERT_EQ(run(dir, "shape dumbbell --set resolution=32 -o " + (dir / "d.off").string() + " --labels " +
                           (dir / "truth.seg").string())
                  .code,
              0);
    const CliRun same = run(dir, "eval --json " + (dir / "d.off").string() + " " + (dir / "truth.seg").string() + " " +
                                     (dir / "truth.seg").string() + " " + (dir / "truth.seg").string());
    ASSERT_EQ(same.code, 0) << same.err;
    const auto j = nlohmann::json::parse(same.out);
    EXPECT_EQ(j["references"].size(), 2u);
    EXPECT_EQ(j["segments"], 3);
    EXPECT_EQ(j["mean"]["one_minus_rand_index"].get<double>(), 0.0);
    EXPECT_EQ(j["mean"]["cut_discrepancy"].get<double>(), 0.0);
    write_file(dir / "short.seg", "0\n1\n");
    expect_one_line_error(run(dir, "eval " + (dir / "d.off").string() + " " + (dir / "short.seg").string() + " " +
                                       (dir / "truth.seg").string()),
                          "has 2 labels but the mesh has");
}

TEST(Cli, SegmentScoresAgainstGroundTruth) {
    TempDir dir;
    const std::string mesh = (dir / "star.ply").string(), seg = (dir / "star.seg").string();
    ASSERT_EQ(run(dir, "shape star -o " + mesh + " --labels " + seg).code, 0);
    const CliRun r = run(dir, "segment " + mesh + " --ground-truth " + seg + " -o " + (dir / "out").string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("parts               6"), std::string::npos) << r.out;
    // The star's own parts as its one reference: the body and five arms, found (1 − RI below
    // 0.05), and the printed score is the report's.
    const auto report = nlohmann::json::parse(read_file(dir / "out" / "report.json"));
    ASSERT_EQ(report["metrics"]["count"], 1);
    const double ri = report["metrics"]["mean"]["one_minus_rand_index"].get<double>();
    EXPECT_GE(ri, 0.0);
    EXPECT_LT(ri, 0.05);
    EXPECT_NE(r.out.find(fmt::format("1-RI {:.4f}", ri)), std::string::npos) << r.out;
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / "config.toml"));
    // Every second of the run in one phase: start, read, the segmentation's phases, score, write;
    // they add up to seconds.run, and the segmentation's to seconds.total.
    const auto& sec = report["seconds"];
    std::vector<std::string> phases;
    double sum = 0.0, inner = 0.0;
    for (const auto& p : sec["wall"]) {
        phases.push_back(p["phase"].get<std::string>());
        const double s = p["seconds"].get<double>();
        EXPECT_GE(s, 0.0) << phases.back();
        sum += s;
        const std::string& name = phases.back();
        if (name != "start" && name != "read" && name != "score" && name != "write") inner += s;
    }
    ASSERT_GE(phases.size(), 7u);
    EXPECT_EQ(phases[0], "start");  // the process's start to reading: libraries, the command line
    EXPECT_EQ(phases[1], "read");
    EXPECT_EQ(phases[2], "grid");
    EXPECT_EQ(phases[3], "level 0");
    EXPECT_EQ(phases[4], "parts");
    EXPECT_EQ(phases[phases.size() - 2], "score");
    EXPECT_EQ(phases.back(), "write");
    EXPECT_NEAR(sum, sec["run"].get<double>(), 1e-9 * sum);
    EXPECT_NEAR(inner, sec["total"].get<double>(), 1e-9 * inner);
}

TEST(Cli, SegmentRejectsBadInputWithOneLine) {
    TempDir dir;
    write_file(dir / "cube.off", skelseg::test::cube_off());
    write_file(dir / "short.seg", "0\n1\n");
    expect_one_line_error(run(dir, "segment " + (dir / "missing.off").string()), "does not exist");
    expect_one_line_error(run(dir, "segment " + (dir / "cube.off").string() + " --ground-truth " +
                                       (dir / "short.seg").string() + " -o " + (dir / "o").string()),
                          "short.seg");
    expect_one_line_error(run(dir, "segment " + (dir / "cube.off").string() + " --set sweep.trough=0.5"),
                          "sweep.trough");
}

// SIGINT in the middle of `run`: a prompt exit 130 with one line, no temporary file anywhere in
// the output, and the next `run` keeps the runs that finished and does the rest.
TEST(Cli, AnInterruptedRunLeavesNoPartialFileAndResumes) {
    TempDir dir;
    write_file(dir / "exp.toml",
               "[experiment]\nname = \"int\"\noutput = \"" + (dir / "out").string() +
                   "\"\n\n[[inputs]]\nshape = \"dumbbell\"\n\n[[inputs]]\nshape = \"star\"\n\n"
                   "[[inputs]]\nshape = \"quadruped\"\n\n[[inputs]]\nshape = \"torus\"\n\n[voxel]\nresolution = 64\n");
    const auto err = dir / "stderr.txt";
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        if (!std::freopen(err.c_str(), "w", stderr) || !std::freopen("/dev/null", "w", stdout)) ::_exit(99);
        ::execl(SKELSEG_BIN, SKELSEG_BIN, "--quiet", "run", (dir / "exp.toml").c_str(), "--jobs", "1",
                static_cast<char*>(nullptr));
        ::_exit(98);
    }
    // Interrupt once the first run has finished and the next has started.
    const auto first = dir / "out" / "runs" / "shape-dumbbell" / "report.json";
    int status = 0;
    bool exited = false;
    for (int i = 0; i < 1200 && !std::filesystem::exists(first); ++i) {
        if (::waitpid(child, &status, WNOHANG) == child) {
            exited = true;
            break;
        }
        ::usleep(50'000);
    }
    ASSERT_FALSE(exited) << "the run ended before it was interrupted: " << read_file(err);
    ASSERT_TRUE(std::filesystem::exists(first));
    ::usleep(200'000);
    ASSERT_EQ(::kill(child, SIGINT), 0);
    const auto sent = std::chrono::steady_clock::now();
    while (::waitpid(child, &status, WNOHANG) != child) {
        ASSERT_LT(std::chrono::steady_clock::now() - sent, std::chrono::seconds(5)) << "no prompt exit after SIGINT";
        ::usleep(10'000);
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    EXPECT_LT(waited, 2.0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 130);
    const std::string message = read_file(err);
    EXPECT_EQ(lines(message), 1u) << message;
    EXPECT_NE(message.find("interrupted by SIGINT"), std::string::npos) << message;
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir / "out"))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_FALSE(std::filesystem::exists(dir / "out" / "runs" / "shape-torus" / "report.json"));

    const CliRun again = run(dir, "--quiet run " + (dir / "exp.toml").string() + " --jobs 1");
    ASSERT_EQ(again.code, 0) << again.err;
    const std::string summary = read_file(dir / "out" / "summary.csv");
    EXPECT_NE(summary.find("shape-dumbbell"), std::string::npos);
    std::istringstream rows(summary);
    std::string header, row;
    std::getline(rows, header);
    std::size_t cached = 0, ok = 0;
    while (std::getline(rows, row)) {
        cached += row.find(",cached,") != std::string::npos;
        ok += row.find(",ok,") != std::string::npos;
    }
    EXPECT_GE(cached, 1u) << summary;
    EXPECT_EQ(cached + ok, 4u) << summary;
}
