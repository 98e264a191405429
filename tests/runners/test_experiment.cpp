#include "core/errors.hpp"
#include "core/labels.hpp"
#include "core/mesh_io.hpp"
#include "runners/experiment.hpp"
#include "runners/parameter_sweep.hpp"
#include "test_support.hpp"
#include "voxel/shapes.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <sstream>

using namespace skelseg;
using skelseg::test::read_file;
using skelseg::test::TempDir;
using skelseg::test::write_file;

namespace {

// Two built-in shapes and one broken mesh file, at a coarse grid.
std::filesystem::path tiny_experiment(const TempDir& dir) {
    write_file(dir / "bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    write_file(dir / "tiny.toml",
               "[experiment]\nname = \"tiny\"\noutput = \"out\"\n\n[[inputs]]\nshape = \"star\"\n\n"
               "[[inputs]]\nshape = \"dumbbell\"\n\n[[inputs]]\nfiles = \"bad.off\"\n\n"
               "[voxel]\nresolution = 48\n");
    return dir / "tiny.toml";
}

std::size_t count_lines(const std::string& s) {
    return static_cast<std::size_t>(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST(Experiment, RunsRecordsFailuresAndResumes) {
    TempDir dir;
    const Experiment ex = load_experiment(tiny_experiment(dir));
    ASSERT_EQ(ex.inputs.size(), 3u);
    EXPECT_EQ(ex.inputs[0].name, "shape-star");
    EXPECT_EQ(ex.inputs[2].name, "bad");
    const Config config = experiment_config(ex, {});
    EXPECT_EQ(config.get_int("voxel.resolution"), 48);

    RunOptions o;
    o.jobs = 2;
    o.quiet_progress = true;
    const auto first = run_experiment(ex, config, ex.output, o);
    ASSERT_EQ(first.size(), 3u);
    EXPECT_EQ(first[0].status, "ok");
    EXPECT_EQ(first[1].status, "ok");
    EXPECT_EQ(first[2].status, "failed");
    EXPECT_NE(first[2].error.find("refers to vertex 7"), std::string::npos) << first[2].error;
    EXPECT_EQ(first[1].values.at("parts"), 3.0);  // the dumbbell: two ends and the bar
    EXPECT_LT(first[1].values.at("one_minus_ri"), 0.05);
    EXPECT_TRUE(std::filesystem::exists(ex.output / "runs" / "shape-star" / "labels.seg"));
    EXPECT_TRUE(std::filesystem::exists(ex.output / "runs" / "bad" / "error.json"));
    const std::string csv = read_file(ex.output / "summary.csv");
    EXPECT_EQ(count_lines(csv), 4u);
    EXPECT_NE(read_file(ex.output / "summary.md").find("| all | 3 | 1 |"), std::string::npos);

    // The second run skips what finished and tries the failed input again.
    const auto second = run_experiment(ex, config, ex.output, o);
    EXPECT_EQ(second[0].status, "cached");
    EXPECT_EQ(second[1].status, "cached");
    EXPECT_EQ(second[2].status, "failed");
    EXPECT_EQ(second[1].values.at("parts"), 3.0);
    // A run another build of the program made is not reused either.
    {
        const auto report_path = ex.output / "runs" / "shape-star" / "report.json";
        auto report = nlohmann::json::parse(read_file(report_path));
        ASSERT_TRUE(report.contains("program"));
        report["program"] = "another build";
        write_file(report_path, report.dump());
        const auto rebuilt = run_experiment(ex, config, ex.output, o);
        EXPECT_EQ(rebuilt[0].status, "ok");
        EXPECT_EQ(rebuilt[1].status, "cached");
    }
    // A changed parameter is not a finished run; --force reruns regardless.
    const auto changed = run_experiment(ex, experiment_config(ex, {"sweep.peak=0.5"}), ex.output, o);
    EXPECT_EQ(changed[0].status, "ok");
    o.force = true;
    o.only = "shape-dumbbell";
    const auto forced = run_experiment(ex, config, ex.output, o);
    ASSERT_EQ(forced.size(), 1u);
    EXPECT_EQ(forced[0].status, "ok");
}

// parts = "human": the dumbbell (three parts of its own) against references of which two have
// two parts (an end cut off) and one three: it comes out in two, and the run is reused after.
TEST(Experiment, ThePartCountOfTheReferencesByModel) {
    TempDir dir;
    const ShapeResult shape = make_shape("dumbbell");
    write_mesh(dir / "db.off", shape.mesh);
    Labels two = shape.labels;
    for (auto& l : two) l = l == 0 ? 0 : 1;
    write_seg(dir / "db_0.seg", two);
    write_seg(dir / "db_1.seg", two);
    write_seg(dir / "db_2.seg", shape.labels);
    write_file(dir / "k.toml",
               "[experiment]\nname = \"k\"\noutput = \"out\"\nparts = \"human\"\n\n[[inputs]]\n"
               "files = \"db.off\"\nground_truth = \"db_*.seg\"\n\n[voxel]\nresolution = 48\n");
    const Experiment ex = load_experiment(dir / "k.toml");
    EXPECT_TRUE(ex.parts_from_references);
    RunOptions o;
    o.quiet_progress = true;
    const auto rows = run_experiment(ex, experiment_config(ex, {}), ex.output, o);
    ASSERT_EQ(rows.size(), 1u);
    ASSERT_EQ(rows[0].status, "ok") << rows[0].error;
    EXPECT_EQ(rows[0].values.at("parts"), 2.0);
    EXPECT_EQ(run_experiment(ex, experiment_config(ex, {}), ex.output, o)[0].status, "cached");
    write_file(dir / "bad.toml", "[experiment]\nname = \"b\"\nparts = \"many\"\n[[inputs]]\nshape = \"star\"\n");
    EXPECT_THROW(load_experiment(dir / "bad.toml"), ConfigError);
}

TEST(Experiment, RejectsBadFiles) {
    TempDir dir;
    write_file(dir / "a.toml", "[experiment]\nname = \"a\"\n[[inputs]]\nfiles = \"nothing-*.off\"\n");
    EXPECT_THROW(load_experiment(dir / "a.toml"), ConfigError);
    write_file(dir / "b.toml", "[experiment]\nname = \"b\"\n[[inputs]]\nshape = \"blob\"\n");
    EXPECT_THROW(load_experiment(dir / "b.toml"), InputError);
    write_file(dir / "c.toml", "[experiment]\nname = \"c\"\n[[inputs]]\nshape = \"star\"\n[voxel]\nresolution = 3\n");
    EXPECT_THROW(experiment_config(load_experiment(dir / "c.toml"), {}), ConfigError);
    write_file(dir / "d.toml", "[experiment]\nname = \"d\"\nspeed = 1\n[[inputs]]\nshape = \"star\"\n");
    EXPECT_THROW(load_experiment(dir / "d.toml"), ConfigError);
    EXPECT_THROW(load_experiment(dir / "missing.toml"), FileError);
}

TEST(ParameterSweep, GridRunsEveryJobAndAggregates) {
    TempDir dir;
    tiny_experiment(dir);
    write_file(dir / "sw.toml",
               "[sweep]\nbase = \"tiny.toml\"\noutput = \"sw\"\n[sweep.grid]\n\"sweep.peak\" = [0.4, 0.6]\n"
               "\"salience.min_area\" = [0.01, 0.45]\n");
    const ParameterSweep sw = load_parameter_sweep(dir / "sw.toml");
    ASSERT_EQ(sw.settings.size(), 4u);
    // Keys in sorted order (TOML tables are unordered), the last key varying fastest.
    EXPECT_EQ(sw.keys, (std::vector<std::string>{"salience.min_area", "sweep.peak"}));
    EXPECT_EQ(setting_sets(sw, 1), (std::vector<std::string>{"salience.min_area=0.01", "sweep.peak=0.6"}));
    run_parameter_sweep(sw, {}, {2, false});
    const std::string all = read_file(sw.output / "sweep.csv");
    EXPECT_EQ(count_lines(all), 1u + 4u * 3u);
    const std::string means = read_file(sw.output / "sweep_means.csv");
    EXPECT_EQ(count_lines(means), 5u);
    // Per setting: 3 runs, 2 ok, 1 failed; min_area 0.45 rejects every dumbbell end (each is
    // about 0.42 of the area), so that setting finds fewer parts.
    std::vector<std::vector<std::string>> rows;
    std::istringstream in(means);
    for (std::string line; std::getline(in, line);) {
        rows.emplace_back();
        std::istringstream cells(line);
        for (std::string c; std::getline(cells, c, ',');) rows.back().push_back(c);
    }
    const auto col =
        static_cast<std::size_t>(std::find(rows[0].begin(), rows[0].end(), "mean_parts") - rows[0].begin());
    ASSERT_LT(col, rows[0].size());
    EXPECT_EQ(rows[1][0], "s000");
    EXPECT_EQ((std::vector<std::string>{rows[1][3], rows[1][4], rows[1][5]}),
              (std::vector<std::string>{"3", "2", "1"}));
    EXPECT_LT(std::stod(rows[3][col]), std::stod(rows[1][col])) << means;
    EXPECT_EQ(collect_parameter_sweep(sw), 8u);

    emit_parameter_sweep(sw, "slurm", "/usr/bin/skelseg", {});
    EXPECT_EQ(count_lines(read_file(sw.output / "jobs.txt")), 12u);
    EXPECT_NE(read_file(sw.output / "sweep.slurm").find("--array=1-12"), std::string::npos);
}

TEST(ParameterSweep, RejectsUnknownKeys) {
    TempDir dir;
    tiny_experiment(dir);
    write_file(dir / "sw.toml", "[sweep]\nbase = \"tiny.toml\"\n[sweep.grid]\n\"sweep.speed\" = [1, 2]\n");
    EXPECT_THROW(load_parameter_sweep(dir / "sw.toml"), ConfigError);
    write_file(dir / "sw2.toml", "[sweep]\nbase = \"tiny.toml\"\n[sweep.grid]\n\"sweep.peak\" = [-1.0]\n");
    EXPECT_THROW(load_parameter_sweep(dir / "sw2.toml"), ConfigError);
}
