// HDF5 files written by h5py (HDF5's Python binding) in one python run for the whole suite:
// every value type in both byte orders, contiguous, chunked, gzip+shuffle and fletcher32
// layouts, a 4-D time series, datasets in groups, grid attributes, and the files to refuse.
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "read/TestUtil.h"

namespace br::test {
namespace {

// ramp() below is the same function as TestUtil's ramp: value = a + i + 7j + 53k, cast (C-style,
// truncating) to the type, stored z, y, x as C order with x fastest.
const char* kWriter = R"PY(
import os
import sys
import numpy as np
import h5py

out = sys.argv[1]
TYPES = ["uint8", "int8", "uint16", "int16", "uint32", "int32", "float32", "float64"]

def ramp(x, y, z, a, dtype):
    k, j, i = np.meshgrid(np.arange(z), np.arange(y), np.arange(x), indexing="ij")
    return (a + i + 7.0 * j + 53.0 * k).astype(dtype)

def start(t):
    return 2.0 if t.startswith("u") else -60.5

with h5py.File(out + "/types.h5", "w") as f:
    for t in TYPES:
        for group, order in (("le", "<"), ("be", ">")):
            f[group + "/" + t] = ramp(5, 4, 3, start(t), np.dtype(t).newbyteorder(order))

with h5py.File(out + "/storage.h5", "w") as f:
    v = ramp(13, 11, 9, 0.25, "float32")
    f["contiguous"] = v
    f.create_dataset("chunked", data=v, chunks=(4, 3, 5))
    f.create_dataset("gzip", data=v, chunks=(4, 3, 5), compression="gzip", shuffle=True)
    f.create_dataset("gzip_be", data=ramp(13, 11, 9, 0.25, ">f8"), chunks=(2, 5, 3),
                     compression="gzip", compression_opts=9, shuffle=True)
    f.create_dataset("fletcher", data=ramp(13, 11, 9, 2, "uint16"), chunks=(9, 11, 1),
                     compression="gzip", fletcher32=True)

with h5py.File(out + "/copy.hdf5", "w") as f:
    f["v"] = ramp(5, 4, 3, 2, "uint8")

with h5py.File(out + "/time.h5", "w") as f:
    steps = np.stack([ramp(5, 4, 3, 1000.0 * t, "int16") for t in range(3)])
    f.create_dataset("series", data=steps, chunks=(1, 2, 4, 5), compression="gzip")

with h5py.File(out + "/groups.h5", "w") as f:
    f["b/y"] = ramp(5, 4, 3, 0, "float32")
    f["a/x"] = ramp(5, 4, 3, 0, "uint8")
    f["a/deeper/z"] = ramp(5, 4, 3, 0, "int16")
    f["c"] = np.stack([ramp(5, 4, 3, 0, "float32")] * 2)
    f["flat"] = np.zeros((4, 5), "float32")
    f["names"] = np.array([b"one", b"two"])
    f["link"] = h5py.SoftLink("/b/y")

with h5py.File(out + "/meta.h5", "w") as f:
    v = f.create_dataset("v", data=ramp(5, 4, 3, 0, "float32"))
    v.attrs["origin"] = [1.5, -2.0, 3.0]
    v.attrs["spacing"] = [0.5, 2.0, 4.0]
    v.attrs["centering"] = "zonal"
    v.attrs["scale_factor"] = 2.5
    v.attrs["add_offset"] = np.float32(-1.0)
    im = f.create_dataset("imagej", data=ramp(5, 4, 3, 0, "uint8"))
    im.attrs["element_size_um"] = np.array([4.0, 2.0, 0.5], "float32")
    im.attrs["centering"] = np.bytes_("Nodal")
    f["plain"] = ramp(5, 4, 3, 0, "uint8")
    f["ints"] = ramp(5, 4, 3, 0, "uint8")
    f["ints"].attrs["spacing"] = np.array([1, 2, 3], "int32")

with h5py.File(out + "/badmeta.h5", "w") as f:
    bad = {"short_origin": ("origin", [1.0, 2.0]), "neg_spacing": ("spacing", [1.0, -2.0, 3.0]),
           "corner": ("centering", "corner"), "text_spacing": ("spacing", "1 2 3"),
           "zero_scale": ("scale_factor", 0.0), "nan_origin": ("origin", [np.nan, 0.0, 0.0]),
           "two_scales": ("scale_factor", [1.0, 2.0]), "numeric_centering": ("centering", 1)}
    for name, (attr, value) in bad.items():
        f[name] = ramp(5, 4, 3, 0, "uint8")
        f[name].attrs[attr] = value

with h5py.File(out + "/unsuitable.h5", "w") as f:
    f["flat"] = np.zeros((4, 5), "float32")
    f["five"] = np.zeros((1, 2, 3, 4, 5), "float32")
    f["channels"] = np.zeros((3, 4, 5, 3), "uint8")
    f["scalar"] = 1.0
    f["empty"] = np.zeros((0, 4, 5), "float32")
    f["int64"] = np.zeros((3, 4, 5), "int64")
    f["uint64"] = np.zeros((3, 4, 5), "uint64")
    f["float16"] = np.zeros((3, 4, 5), "float16")
    f["compound"] = np.zeros((3, 4, 5), [("a", "f4"), ("b", "i4")])
    f["strings"] = np.full((3, 4, 5), b"text")
    f["bool"] = np.zeros((3, 4, 5), bool)
    f.create_dataset("vector", shape=(3, 4, 5), dtype=np.dtype(("f4", (3,))))
    f.create_dataset("lzf", data=np.zeros((3, 4, 5), "float32"), compression="lzf")
    f.create_group("group")

with h5py.File(out + "/empty.h5", "w") as f:
    f.create_group("nothing")

with h5py.File(out + "/truncated.h5", "w") as f:
    f["v"] = np.zeros((32, 32, 32), "float32")
for name, size in (("truncated.h5", None), ("cut.h5", 100)):
    data = open(out + "/truncated.h5", "rb").read()
    open(out + "/" + name, "wb").write(data[: size or len(data) // 2])

with h5py.File(out + "/damaged.h5", "w") as f:
    d = f.create_dataset("v", data=ramp(13, 11, 9, 0.25, "float32"), chunks=(4, 3, 5),
                         compression="gzip")
    chunk = d.id.get_chunk_info(0)  # the chunk at (0, 0, 0)
with open(out + "/damaged.h5", "r+b") as f:
    f.seek(chunk.byte_offset + chunk.size // 3)
    f.write(bytes(range(0, 250, 25)))

open(out + "/text.h5", "w").write("this is a text file, not HDF5\n")
os.mkdir(out + "/folder.h5")
)PY";

// A python3 that imports h5py and numpy: Debian's /usr/bin/python3 first, because a pyenv or
// virtualenv python3 earlier on PATH usually lacks Debian's python3-h5py.
std::string pythonWithH5py() {
  for (std::string p : {"/usr/bin/python3", "python3"})
    if (std::system((p + " -c 'import h5py, numpy' >/dev/null 2>&1").c_str()) == 0) return p;
  return "";
}

const Vec3i kDims{5, 4, 3};
const Vec3i kBig{13, 11, 9};

class Hdf5 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir;
    const std::string python = pythonWithH5py();
    if (python.empty()) {
      problem_ =
          "no python3 imports h5py and numpy, which write this suite's HDF5 files (Debian: "
          "apt-get install python3-h5py)";
      return;
    }
    writeText(dir_->file("write.py"), kWriter);
    const std::string cmd = python + " " + dir_->file("write.py") + " " + dir_->file("") + " 2>&1";
    FILE* p = popen(cmd.c_str(), "r");
    std::string output;
    char buf[512];
    while (p && fgets(buf, sizeof buf, p)) output += buf;
    if (!p || pclose(p) != 0) problem_ = "the h5py writer failed: " + cmd + "\n" + output;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { ASSERT_TRUE(problem_.empty()) << problem_; }
  static std::string file(const std::string& name) { return dir_->file(name); }

  static TempDir* dir_;
  static std::string problem_;
};
TempDir* Hdf5::dir_ = nullptr;
std::string Hdf5::problem_;

template <typename T>
void checkType(const std::string& path, const std::string& name, ScalarType type) {
  const auto values = ramp<T>(kDims, std::is_unsigned_v<T> ? 2.0 : -60.5);
  for (std::string group : {"le", "be"}) {
    const std::string dataset = "/" + group + "/" + name;
    auto s = openVolume(path + ":" + dataset);
    EXPECT_EQ(s->info().dims, kDims);
    EXPECT_EQ(s->info().type, type) << dataset;
    EXPECT_EQ(s->info().variable, dataset);
    EXPECT_EQ(s->formatName(), "hdf5");
    EXPECT_EQ(readAll<T>(*s), values) << dataset;
    for (const Box3i& b : awkwardBoxes(kDims))
      EXPECT_EQ(readPart<T>(*s, b), cut(values, kDims, b)) << dataset;
  }
}

TEST_F(Hdf5, ReadsEveryTypeInBothByteOrders) {
  const std::string path = file("types.h5");
  checkType<uint8_t>(path, "uint8", ScalarType::UInt8);
  checkType<int8_t>(path, "int8", ScalarType::Int8);
  checkType<uint16_t>(path, "uint16", ScalarType::UInt16);
  checkType<int16_t>(path, "int16", ScalarType::Int16);
  checkType<uint32_t>(path, "uint32", ScalarType::UInt32);
  checkType<int32_t>(path, "int32", ScalarType::Int32);
  checkType<float>(path, "float32", ScalarType::Float32);
  checkType<double>(path, "float64", ScalarType::Float64);
  // The same dataset through --var, and with a relative path or a trailing slash.
  auto v = openVolume(path, {"/be/int16", 0});
  EXPECT_EQ(v->info().variable, "/be/int16");
  EXPECT_EQ(readAll<int16_t>(*v), ramp<int16_t>(kDims, -60.5));
  EXPECT_EQ(openVolume(path + ":be/int16")->info().variable, "/be/int16");
  EXPECT_EQ(openVolume(path + ":/be/int16/")->info().variable, "/be/int16");
  EXPECT_EQ(openVolume(path + ":/be/int16", {"/be/int16", 0})->info().variable, "/be/int16");
}

TEST_F(Hdf5, ReadsContiguousChunkedAndCompressedLayouts) {
  const auto floats = ramp<float>(kBig, 0.25);
  std::vector<Box3i> boxes = awkwardBoxes(kBig);
  // Boxes across chunk edges, inside one chunk, and one-value-thick in each axis.
  boxes.push_back({{3, 2, 3}, {11, 10, 8}});
  boxes.push_back({{5, 3, 4}, {9, 6, 8}});
  boxes.push_back({{0, 5, 0}, {13, 6, 9}});
  boxes.push_back({{7, 0, 0}, {8, 11, 9}});
  boxes.push_back({{0, 0, 8}, {13, 11, 9}});
  const std::vector<std::pair<std::string, std::string>> layouts = {
      {"contiguous", "hdf5"},
      {"chunked", "hdf5 (chunked)"},
      {"gzip", "hdf5 (chunked, shuffle+deflate)"}};
  for (const auto& [name, format] : layouts) {
    auto s = openVolume(file("storage.h5") + ":/" + name);
    EXPECT_EQ(s->info().dims, kBig);
    EXPECT_EQ(s->formatName(), format);
    EXPECT_EQ(readAll<float>(*s), floats) << name;
    for (const Box3i& b : boxes) EXPECT_EQ(readPart<float>(*s, b), cut(floats, kBig, b)) << name;
  }
  auto be = openVolume(file("storage.h5") + ":/gzip_be");
  EXPECT_EQ(be->info().type, ScalarType::Float64);
  const auto doubles = ramp<double>(kBig, 0.25);
  EXPECT_EQ(readAll<double>(*be), doubles);
  for (const Box3i& b : boxes) EXPECT_EQ(readPart<double>(*be, b), cut(doubles, kBig, b));
  auto fl = openVolume(file("storage.h5") + ":/fletcher");
  EXPECT_EQ(fl->formatName(), "hdf5 (chunked, deflate+fletcher32)");
  const auto shorts = ramp<uint16_t>(kBig, 2.0);
  EXPECT_EQ(readAll<uint16_t>(*fl), shorts);
  for (const Box3i& b : boxes) EXPECT_EQ(readPart<uint16_t>(*fl, b), cut(shorts, kBig, b));
  // .hdf5 files route here too, and a bare file with one dataset needs no name.
  auto copy = openVolume(file("copy.hdf5"));
  EXPECT_EQ(copy->info().variable, "/v");
  EXPECT_EQ(readAll<uint8_t>(*copy), ramp<uint8_t>(kDims, 2.0));
}

TEST_F(Hdf5, ReadBoxesWithoutMpiReadsEachBox) {
  auto s = openVolume(file("storage.h5") + ":/gzip");
  const auto floats = ramp<float>(kBig, 0.25);
  std::vector<Box3i> boxes = awkwardBoxes(kBig);
  boxes.push_back({{4, 4, 4}, {4, 9, 9}});  // empty: skipped
  std::vector<std::vector<float>> out;
  std::vector<BoxRead> reads;
  for (const Box3i& b : boxes) out.emplace_back(size_t(b.count()), -1.0f);
  for (size_t i = 0; i < boxes.size(); ++i) reads.push_back({boxes[i], out[i].data()});
  SingleProcess one;
  std::atomic<int64_t> progress{0};
  s->readBoxes(reads, IoContext{&one, IoMode::Collective, &progress});
  int64_t bytes = 0;
  for (size_t i = 0; i < boxes.size(); ++i) {
    EXPECT_EQ(out[i], cut(floats, kBig, boxes[i])) << i;
    bytes += boxes[i].count() * 4;
  }
  EXPECT_EQ(progress.load(), bytes);
}

TEST_F(Hdf5, FourDimensionalDatasetsReadTheChosenTimeStep) {
  for (int t : {2, 0, 1}) {
    auto s = openVolume(file("time.h5"), {"", t});
    EXPECT_EQ(s->info().variable, "/series");
    EXPECT_EQ(s->info().dims, kDims);
    EXPECT_EQ(s->info().timeSteps, 3);
    EXPECT_EQ(s->info().timeStep, t);
    EXPECT_TRUE(s->timeValues().empty());
    const auto values = ramp<int16_t>(kDims, 1000.0 * t);
    EXPECT_EQ(readAll<int16_t>(*s), values) << t;
    for (const Box3i& b : awkwardBoxes(kDims))
      EXPECT_EQ(readPart<int16_t>(*s, b), cut(values, kDims, b)) << t;
  }
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(file("time.h5"), {"", 3});
      },
      {"time.h5", "3 time steps (0 to 2)", "time step 3"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(file("types.h5"), {"", 1});
      },
      {"1 time step (0)", "time step 1"}));
}

TEST_F(Hdf5, ListsDatasetsInGroupsAndChoosesTheFirstByName) {
  const std::string path = file("groups.h5");
  auto s = openVolume(path);
  // Soft links, 2-D and string datasets are not listed.
  EXPECT_EQ(s->info().variables, (std::vector<std::string>{"/a/deeper/z", "/a/x", "/b/y", "/c"}));
  EXPECT_EQ(s->info().variable, "/a/deeper/z");
  EXPECT_EQ(s->info().type, ScalarType::Int16);
  auto y = openVolume(path, {"/b/y", 0});
  EXPECT_EQ(y->info().type, ScalarType::Float32);
  EXPECT_EQ(readAll<float>(*y), ramp<float>(kDims, 0));
  auto c = openVolume(path + ":/c", {"", 1});
  EXPECT_EQ(c->info().timeSteps, 2);
  EXPECT_EQ(readAll<float>(*c), ramp<float>(kDims, 0));
  // A soft link opens when named in the input (--var accepts only the listed names).
  EXPECT_EQ(readAll<float>(*openVolume(path + ":/link")), ramp<float>(kDims, 0));
  EXPECT_EQ(openVolume(file("types.h5"))->info().variables.size(), 16u);
  EXPECT_EQ(openVolume(file("types.h5"))->info().variable, "/be/float32");

  const std::vector<std::pair<std::string, std::vector<std::string>>> bad = {
      {":/nogroup/x", {"has no group '/nogroup'", "/a/deeper/z, /a/x, /b/y, /c"}},
      {":/a/nothere", {"has no dataset '/a/nothere'", "/a/x"}},
      {":/a", {"'/a' is a group, not a dataset"}},
      {":/", {"'/' is a group, not a dataset"}},
      {":/a/x/y", {"'/a/x' is a dataset, not a group"}},
      {":/flat", {"dataset '/flat' is 2-D (4x5)", "3-D (z, y, x) and 4-D (t, z, y, x)"}},
      {":/names", {"dataset '/names' is 1-D"}},
  };
  for (const auto& [suffix, needles] : bad) {
    auto n = needles;
    n.push_back("groups.h5");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(path + suffix); }, n)) << suffix;
  }
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path + ":/a/x", {"/b/y", 0});
      },
      {"names the dataset '/a/x'", "--var names '/b/y'"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"/link", 0});
      },
      {"has no variable '/link'", "/a/deeper/z, /a/x, /b/y, /c"}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        openVolume(path, {"/zzz", 0});
      },
      {"has no dataset '/zzz'"}));
}

TEST_F(Hdf5, GridAndValueTransformComeFromAttributes) {
  auto v = openVolume(file("meta.h5"));
  EXPECT_EQ(v->info().variable, "/imagej");  // the first of four, by name
  v = openVolume(file("meta.h5") + ":/v");
  EXPECT_EQ(v->info().centering, Centering::Zonal);
  EXPECT_DOUBLE_EQ(v->info().origin.x, 1.5);
  EXPECT_DOUBLE_EQ(v->info().origin.y, -2.0);
  EXPECT_DOUBLE_EQ(v->info().origin.z, 3.0);
  EXPECT_DOUBLE_EQ(v->info().spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(v->info().spacing.y, 2.0);
  EXPECT_DOUBLE_EQ(v->info().spacing.z, 4.0);
  EXPECT_DOUBLE_EQ(v->info().valueScale, 2.5);
  EXPECT_DOUBLE_EQ(v->info().valueOffset, -1.0);
  EXPECT_EQ(v->info().type, ScalarType::Float32);  // the stored type is kept
  // element_size_um lists z, y, x, as ImageJ and ilastik write it.
  auto im = openVolume(file("meta.h5") + ":/imagej");
  EXPECT_EQ(im->info().centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(im->info().spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(im->info().spacing.y, 2.0);
  EXPECT_DOUBLE_EQ(im->info().spacing.z, 4.0);
  auto plain = openVolume(file("meta.h5") + ":/plain");
  EXPECT_EQ(plain->info().centering, Centering::Nodal);
  EXPECT_DOUBLE_EQ(plain->info().origin.x, 0.0);
  EXPECT_DOUBLE_EQ(plain->info().spacing.y, 1.0);
  EXPECT_DOUBLE_EQ(plain->info().valueScale, 1.0);
  EXPECT_DOUBLE_EQ(plain->info().valueOffset, 0.0);
  EXPECT_DOUBLE_EQ(openVolume(file("meta.h5") + ":/ints")->info().spacing.z, 3.0);

  const std::vector<std::pair<std::string, std::vector<std::string>>> bad = {
      {"short_origin", {"'origin'", "has 2 values", "must have 3 (x, y, z)"}},
      {"neg_spacing", {"'spacing'", "three positive numbers"}},
      {"corner", {"'centering'", "is 'corner'", "'nodal' or 'zonal'"}},
      {"text_spacing", {"'spacing'", "is not numeric"}},
      {"zero_scale", {"'scale_factor'", "is 0"}},
      {"nan_origin", {"'origin'", "not finite"}},
      {"two_scales", {"'scale_factor'", "has 2 values"}},
      {"numeric_centering", {"'centering'", "must be one string"}},
  };
  for (const auto& [name, needles] : bad) {
    auto n = needles;
    n.push_back("badmeta.h5");
    n.push_back("dataset '/" + name + "'");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("badmeta.h5") + ":/" + name); }, n))
        << name;
  }
}

TEST_F(Hdf5, RefusesDatasetsItCannotRead) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> bad = {
      {"flat", {"is 2-D (4x5)"}},
      {"five", {"is 5-D (1x2x3x4x5)"}},
      {"channels", {"is 4-D (3x4x5x3)", "components per voxel (z, y, x, c)", "(t, z, y, x)"}},
      {"scalar", {"holds a single value"}},
      {"empty", {"dimensions 0x4x5", "1 to 2^31-1"}},
      {"int64", {"holds int64", "uint8, int8, uint16, int16, uint32, int32, float32 or float64"}},
      {"uint64", {"holds uint64"}},
      {"float16", {"holds float16"}},
      {"compound", {"holds compound values"}},
      {"strings", {"holds strings"}},
      {"bool", {"holds enum values"}},
      {"vector", {"holds array values (several components each)"}},
      {"lzf", {"filter 'lzf' (32000)", "does not have", "gzip"}},
      {"group", {"'/group' is a group"}},
  };
  for (const auto& [name, needles] : bad) {
    auto n = needles;
    n.push_back("unsuitable.h5");
    n.push_back("'/" + name + "'");
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("unsuitable.h5") + ":/" + name); }, n))
        << name;
    EXPECT_TRUE(throwsWith<InputError>(
        [&] {
          openVolume(file("unsuitable.h5"), {"/" + name, 0});
        },
        n))
        << name;
  }
  // A bare file with nothing readable says why for each dataset.
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("unsuitable.h5")); },
                                     {"unsuitable.h5", "has no dataset brickray can read",
                                      "/bool holds enum values", "/compound holds compound"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("empty.h5")); },
                                     {"empty.h5", "holds no datasets"}));
}

TEST_F(Hdf5, RefusesFilesThatAreNotHdf5OrAreCutShort) {
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("text.h5")); },
                                     {"text.h5", "not an HDF5 file"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("truncated.h5")); },
                                     {"truncated.h5", "HDF5: truncated file", "cut short"}));
  EXPECT_TRUE(
      throwsWith<InputError>([&] { openVolume(file("cut.h5") + ":/v"); }, {"cut.h5", "cut short"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("nothere.h5") + ":/v"); },
                                     {"Cannot open", "nothere.h5'", "No such file"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(file("folder.h5")); },
                                     {"folder.h5", "not a regular file"}));
}

TEST_F(Hdf5, DamagedCompressedDataFailsWhenReadNotBefore) {
  auto s = openVolume(file("damaged.h5"));
  EXPECT_TRUE(throwsWith<InputError>([&] { readAll<float>(*s); },
                                     {"damaged.h5", "dataset '/v'", "0,0,0 to 13,11,9", "HDF5: "}));
  EXPECT_TRUE(throwsWith<InputError>(
      [&] {
        readPart<float>(*s, {{1, 1, 1}, {2, 2, 2}});
      },
      {"damaged.h5", "1,1,1 to 2,2,2"}));
  // Chunks the damage does not touch still read, before and after the failure.
  const Box3i far{{5, 3, 4}, kBig};
  EXPECT_EQ(readPart<float>(*s, far), cut(ramp<float>(kBig, 0.25), kBig, far));
}

}  // namespace
}  // namespace br::test
