// openVolume's choice of reader by name and its errors for inputs no reader takes.
#include "read/Readers.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

TEST(Registry, ChoosesTheReaderByName) {
  TempDir dir;
  writeValues(dir.file("a_2x2x2_uint8.RAW"), std::vector<uint8_t>(8, 3));  // any case
  EXPECT_EQ(openVolume(dir.file("a_2x2x2_uint8.RAW"))->formatName(), "raw");
  EXPECT_EQ(openVolume("builtin:shells:4")->formatName(), "builtin shells");
}

TEST(Registry, RefusesEmptyMissingAndUnknownInputs) {
  TempDir dir;
  EXPECT_TRUE(throwsWith<UsageError>([] { openVolume(""); }, {"No input"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("scan.xyz")); },
                                     {"Cannot open", "scan.xyz", "No such file"}));
  writeText(dir.file("scan.xyz"), "<VTKFile/>");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("scan.xyz")); },
                                     {"scan.xyz", "not a format brickray reads", ".bov"}));
}

TEST(Registry, SingleStepInputsRefuseOtherTimeStepsAndVariables) {
  EXPECT_TRUE(throwsWith<UsageError>(
      [] {
        openVolume("builtin:noise:4", {"", 1});
      },
      {"builtin:noise:4", "1 time step (0)", "time step 1"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [] {
        openVolume("builtin:noise:4", {"rho", 0});
      },
      {"no variable 'rho'", "it has value"}));
  EXPECT_NO_THROW(openVolume("builtin:noise:4", {"value", 0}));
}

// A variable that is a path inside the file (HDF5 /group/name) may be named from the root
// without its leading '/'; any other name must be one of the input's variables.
TEST(Registry, VariablePathsMayOmitTheLeadingSlash) {
  VolumeInfo info;
  info.variables = {"/a/b", "/t"};
  EXPECT_NO_THROW(checkOptions(info, {"/t", 0}, "f.h5"));
  EXPECT_NO_THROW(checkOptions(info, {"a/b", 0}, "f.h5"));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        checkOptions(info, {"b", 0}, "f.h5");
      },
      {"f.h5", "no variable 'b'", "/a/b, /t"}));
}

}  // namespace
}  // namespace br::test
