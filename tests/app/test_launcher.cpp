// How brickray tells that a launcher started it as one of several ranks (a build without MPI
// refuses then, instead of P processes racing to write one file), and how many threads a rank
// really runs.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <map>

#include "app/Launcher.h"
#include "app/RankThreads.h"

namespace br {
namespace {

Launch launchWith(std::map<std::string, std::string> vars) {
  return detectLaunch([&](const char* v) -> const char* {
    auto it = vars.find(v);
    return it == vars.end() ? nullptr : it->second.c_str();
  });
}

TEST(Launcher, EachLauncherIsRecognised) {
  EXPECT_FALSE(launchWith({}).underLauncher);
  EXPECT_EQ(refuseWithoutMpi(launchWith({})), "");
  EXPECT_FALSE(
      launchWith({{"HOME", "/root"}, {"SLURM_NTASKS", "8"}, {"SLURM_PROCID", "0"}}).underLauncher)
      << "a Slurm batch script's own environment is no launch";
  struct Case {
    std::map<std::string, std::string> env;
    int ranks, rank;
  };
  for (const Case& c : {Case{{{"OMPI_COMM_WORLD_SIZE", "4"}, {"OMPI_COMM_WORLD_RANK", "1"}}, 4, 1},
                        Case{{{"PMI_SIZE", "3"}, {"PMI_RANK", "0"}}, 3, 0},
                        Case{{{"SLURM_STEP_NUM_TASKS", "16"}, {"SLURM_PROCID", "5"}}, 16, 5},
                        Case{{{"PMIX_RANK", "2"}}, 0, 2}}) {
    Launch l = launchWith(c.env);
    EXPECT_TRUE(l.underLauncher) << c.env.begin()->first;
    EXPECT_EQ(l.ranks, c.ranks) << c.env.begin()->first;
    EXPECT_EQ(l.rank, c.rank) << c.env.begin()->first;
    std::string why = refuseWithoutMpi(l);
    EXPECT_NE(why.find("without MPI"), std::string::npos) << why;
    EXPECT_NE(why.find(l.variable), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  }
  // One rank under a launcher is one process: it may run without MPI.
  Launch one = launchWith({{"OMPI_COMM_WORLD_SIZE", "1"}, {"PMIX_RANK", "0"}});
  EXPECT_TRUE(one.underLauncher);
  EXPECT_EQ(refuseWithoutMpi(one), "");
  // A size that is not a number tells nothing about the size, but is still a launch.
  Launch bad = launchWith({{"PMI_SIZE", "many"}});
  EXPECT_TRUE(bad.underLauncher);
  EXPECT_NE(refuseWithoutMpi(bad), "");
}

TEST(RankThreads, RunsAndReportsTheAskedThreadsBeyondTheCores) {
  const int asked = tbb::info::default_concurrency() + 2;
  {
    // What brickray did before: global_control alone leaves the implicit arena at the cores.
    tbb::global_control cap(tbb::global_control::max_allowed_parallelism, size_t(asked));
    EXPECT_LT(threadsAtOnce(asked, std::chrono::seconds(1)), asked);
  }
  RankThreads t(asked);
  EXPECT_EQ(t.asked(), asked);
  EXPECT_EQ(t.running(), asked);
  EXPECT_EQ(t.run([&] { return threadsAtOnce(asked, std::chrono::seconds(1)); }), asked);
  RankThreads one(1);
  EXPECT_EQ(one.running(), 1);
  EXPECT_EQ(one.run([] { return threadsAtOnce(3, std::chrono::seconds(1)); }), 1);
}

}  // namespace
}  // namespace br
