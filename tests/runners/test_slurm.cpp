// The Slurm side of a sweep that needs no cluster: the array lists, squeue's lines, the emitted
// script and job lines, and the errors without sbatch. The cluster itself:
// tests/slurm/sweep_on_slurm.sh.
#include "runners/slurm.hpp"

#include "core/errors.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

using namespace skelseg;
using namespace skelseg::test;

TEST(Slurm, ArraySpecJoinsRuns) {
    EXPECT_EQ(array_spec({}), "");
    EXPECT_EQ(array_spec({7}), "7");
    EXPECT_EQ(array_spec({5, 1, 2, 3, 3}), "1-3,5");
    EXPECT_EQ(array_spec({2, 4, 6, 7, 8, 10}), "2,4,6-8,10");
}

TEST(Slurm, SqueueTasksAreThoseOfTheSweepsScript) {
    const std::string out =
        "3 RUNNING /data/sw/sweep.slurm\n"
        "4 PENDING /data/sw/sweep.slurm\n"
        "4 PENDING /data/other/sweep.slurm\n"
        "N/A RUNNING /data/sw/sweep.slurm\n"
        "12 PENDING /data/sw dir/sweep.slurm\n"
        "\n";
    const auto tasks = parse_squeue_tasks(out, "/data/sw/sweep.slurm");
    ASSERT_EQ(tasks.size(), 2u);
    EXPECT_EQ(tasks.at(3), "RUNNING");
    EXPECT_EQ(tasks.at(4), "PENDING");
    EXPECT_EQ(parse_squeue_tasks(out, "/data/sw dir/sweep.slurm").at(12), "PENDING");
}

TEST(Slurm, ShellQuoteSurvivesTheShell) {
    const std::string s = "it's a \"path\" with $HOME and `x`";
    const CommandResult r = run_shell("printf %s " + shell_quote(s));
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.output, s);
    EXPECT_EQ(run_shell("exit 3").status, 3);
}

TEST(Slurm, EmittedScriptRunsEachTaskWithSlurmsCpus) {
    TempDir dir;
    write_file(dir / "e.toml",
               "[experiment]\nname = \"e\"\n[[inputs]]\nshape = \"star\"\n[[inputs]]\nshape = \"torus\"\n");
    write_file(dir / "s.toml",
               "[sweep]\nbase = \"e.toml\"\noutput = \"out\"\n[sweep.grid]\n\"sweep.peak\" = [0.3, 0.5]\n");
    const ParameterSweep sw = load_parameter_sweep(dir / "s.toml");
    emit_parameter_sweep(sw, "slurm", "/opt/skelseg", {}, 3);
    const std::string script = read_file(sw.output / "sweep.slurm");
    EXPECT_NE(script.find("#SBATCH --array=1-4\n"), std::string::npos) << script;
    EXPECT_NE(script.find("#SBATCH --cpus-per-task=3\n"), std::string::npos) << script;
    EXPECT_NE(script.find("/out/slurm/task-%a.err\n"), std::string::npos) << script;
    EXPECT_TRUE(std::filesystem::is_directory(sw.output / "slurm"));  // Slurm does not create it
    // Line 3 is setting 1's first input, and it runs with SLURM_CPUS_PER_TASK threads.
    const std::string jobs = read_file(sw.output / "jobs.txt");
    std::size_t at = 0;
    for (int i = 0; i < 2; ++i) at = jobs.find('\n', at) + 1;
    const std::string line3 = jobs.substr(at, jobs.find('\n', at) - at);
    EXPECT_NE(line3.find("--threads \"${SLURM_CPUS_PER_TASK:-1}\" run"), std::string::npos) << line3;
    EXPECT_NE(line3.find("--only 'shape-star' --set 'sweep.peak=0.5'"), std::string::npos) << line3;
    const auto jobs_list = sweep_jobs(sw);
    ASSERT_EQ(jobs_list.size(), 4u);
    EXPECT_EQ(jobs_list[2].task, 3u);
    EXPECT_EQ(jobs_list[2].setting, 1u);
    EXPECT_EQ(jobs_list[2].row.name, "shape-star");
    EXPECT_EQ(jobs_list[2].row.status, "missing");
    EXPECT_THROW(emit_parameter_sweep(sw, "slurm", "/opt/skelseg", {}, 0), ConfigError);
}

TEST(Slurm, SubmitWithoutAClusterIsOneInputError) {
    TempDir dir;
    write_file(dir / "e.toml", "[experiment]\nname = \"e\"\n[[inputs]]\nshape = \"star\"\n");
    write_file(dir / "s.toml", "[sweep]\nbase = \"e.toml\"\noutput = \"out\"\n[sweep.grid]\n\"sweep.peak\" = [0.3]\n");
    const ParameterSweep sw = load_parameter_sweep(dir / "s.toml");
    EXPECT_THROW(submit_sweep(sw), InputError);  // not emitted yet
    emit_parameter_sweep(sw, "slurm", "/opt/skelseg", {});
    // An sbatch that fails as one does without a controller, first on PATH for this test.
    std::filesystem::create_directories(dir / "bin");
    write_file(dir / "bin" / "sbatch",
               "#!/bin/sh\necho 'sbatch: error: Batch job submission failed: no controller' >&2\nexit 1\n");
    std::filesystem::permissions(dir / "bin" / "sbatch", std::filesystem::perms::owner_all);
    struct PathGuard {
        std::string saved = std::getenv("PATH") ? std::getenv("PATH") : "";
        ~PathGuard() { setenv("PATH", saved.c_str(), 1); }
    } guard;
    setenv("PATH", ((dir / "bin").string() + ":" + guard.saved).c_str(), 1);
    try {
        submit_sweep(sw);
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no controller"), std::string::npos) << e.what();
    }
    EXPECT_TRUE(active_sweep_tasks(sw).empty());  // never submitted: squeue is not asked
}
