// VisIt .visit lists: one file per time step, each step's header checked at open, --time picks
// the step whose data is read, times from the steps' own headers.
#include "read/TestUtil.h"

namespace br::test {
namespace {

const Vec3i kDims{4, 3, 2};

void writeStep(const TempDir& dir, int step, const std::string& extra = "",
               const std::string& size = "4 3 2") {
  const std::string data = "step" + std::to_string(step) + ".raw";
  writeValues(dir.file(data), ramp<float>(kDims, 100.0 * step));
  writeText(dir.file("step" + std::to_string(step) + ".bov"),
            "DATA_FILE: " + data + "\nDATA_SIZE: " + size + "\nDATA_FORMAT: FLOAT\n" + extra);
}

TEST(TimeSeries, EachStepIsItsOwnFile) {
  TempDir dir;
  for (int i = 0; i < 3; ++i) writeStep(dir, i, "TIME: " + std::to_string(0.5 * i) + "\n");
  writeText(dir.file("run.visit"),
            "# three steps\n!NBLOCKS 1\nstep0.bov\n\nstep1.bov\nstep2.bov\n");
  for (int t = 0; t < 3; ++t) {
    auto s = openVolume(dir.file("run.visit"), {"", t});
    EXPECT_EQ(s->info().timeSteps, 3);
    EXPECT_EQ(s->info().timeStep, t);
    EXPECT_EQ(s->info().dims, kDims);
    EXPECT_EQ(s->formatName(), "time series of bov");
    EXPECT_EQ(s->timeValues(), (std::vector<double>{0, 0.5, 1.0}));
    EXPECT_EQ(readAll<float>(*s), ramp<float>(kDims, 100.0 * t));
  }
}

TEST(TimeSeries, StepsWithoutTimesAreNumbered) {
  TempDir dir;
  writeStep(dir, 0, "TIME: 7\n");
  writeStep(dir, 1);
  writeText(dir.file("run.visit"), "step0.bov\nstep1.bov\n");
  EXPECT_EQ(openVolume(dir.file("run.visit"))->timeValues(), (std::vector<double>{0, 1}));
}

TEST(TimeSeries, RefusesListsItCannotUse) {
  TempDir dir;
  writeStep(dir, 0);
  writeStep(dir, 1, "", "4 3 1");
  writeValues(dir.file("step2.raw"), ramp<double>(kDims));
  writeText(dir.file("step2.bov"), "DATA_FILE: step2.raw\nDATA_SIZE: 4 3 2\nDATA_FORMAT: DOUBLE\n");
  struct Bad {
    std::string list;
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {"", {"lists no files"}},
      {"# only a comment\n", {"lists no files"}},
      {"step0.bov\nstep1.bov\n", {"step 1", "step1.bov", "4x3x1", "step 0 is 4x3x2"}},
      {"step0.bov\nstep2.bov\n", {"step 1", "float64", "float32"}},
      {"!NBLOCKS 2\nstep0.bov\nstep1.bov\n", {"!NBLOCKS 2", "one file per time step"}},
      {"step0.bov\nother.visit\n", {"another .visit file"}},
  };
  for (const Bad& b : cases) {
    writeText(dir.file("run.visit"), b.list);
    auto needles = b.needles;
    needles.push_back("run.visit");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("run.visit")); }, needles))
        << b.list;
  }
  writeText(dir.file("run.visit"), "step0.bov\nmissing.bov\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("run.visit")); },
                                     {"missing.bov", "No such file"}));
  writeText(dir.file("run.visit"), "step0.bov\n");
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(dir.file("run.visit"), {"", 1});
      },
      {"run.visit", "1 time steps", "time step 1"}));
}

// An ascii legacy VTK step: a valid header, then `values` as its 24 values.
void writeAsciiStep(const TempDir& dir, const std::string& name, const std::string& values) {
  writeText(dir.file(name),
            "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4 3 2\n"
            "ORIGIN 0 0 0\nSPACING 1 1 1\nPOINT_DATA 24\nSCALARS v float 1\n"
            "LOOKUP_TABLE default\n" +
                values + "\n");
}

// Open reads the steps' headers only: a step whose values are damaged after a valid header opens
// (and its neighbours render); it fails when it is the step read.
TEST(TimeSeries, OpenChecksTheOtherStepsHeadersOnly) {
  TempDir dir;
  std::string good, bad;
  for (int i = 0; i < 24; ++i) {
    good += std::to_string(i) + " ";
    bad += i == 10 ? "garbage " : std::to_string(i) + " ";
  }
  writeAsciiStep(dir, "s0.vtk", good);
  writeAsciiStep(dir, "s1.vtk", bad);
  writeText(dir.file("run.visit"), "s0.vtk\ns1.vtk\n");
  auto s = openVolume(dir.file("run.visit"), {"", 0});
  EXPECT_EQ(s->info().timeSteps, 2);
  std::vector<float> want(24);
  for (int i = 0; i < 24; ++i) want[size_t(i)] = float(i);
  EXPECT_EQ(readAll<float>(*s), want);
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        readAll<float>(*openVolume(dir.file("run.visit"), {"", 1}));
      },
      {"s1.vtk", "value 10", "'garbage'"}));
  // A step of another grid is still refused at open, from its header.
  std::string text =
      "# vtk DataFile Version 3.0\nt\nASCII\nDATASET STRUCTURED_POINTS\n"
      "DIMENSIONS 4 3 1\nORIGIN 0 0 0\nSPACING 1 1 1\nPOINT_DATA 12\n"
      "SCALARS v float 1\nLOOKUP_TABLE default\nnot numbers at all\n";
  writeText(dir.file("s2.vtk"), text);
  writeText(dir.file("run.visit"), "s0.vtk\ns2.vtk\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("run.visit")); },
                                     {"step 1", "4x3x1", "step 0 is 4x3x2"}));
}

TEST(TimeSeries, RefusesHugeLists) {
  TempDir dir;
  writeStep(dir, 0);
  writeText(dir.file("long.visit"), "step0.bov\n" + std::string(9000, 'a') + "\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("long.visit")); },
                                     {"long.visit", "line 2 has 9000 characters", "8192"}));
}

}  // namespace
}  // namespace br::test
