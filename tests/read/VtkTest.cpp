// VTK image data written by VTK's own writers (vtkXMLImageDataWriter, vtkStructuredPointsWriter
// and vtkDataSetWriter of VTK's Python, run once for all Vtk suites): every type in
// every XML encoding (ascii, inline base64, appended raw and base64; zlib blocks of 64 bytes or
// none; UInt32 and UInt64 headers; both byte orders), pieces, flipped axes, legacy ASCII and
// BINARY files, and every input the readers refuse, most of them VTK's files cut or edited.
#include <cstdlib>
#include <filesystem>

#include "read/Parse.h"
#include "read/TestUtil.h"

namespace br::test {
namespace {

// The writer: a VTK image source that fills any extent it is asked for with the ramp
// a + i + 7j + 53k (i, j, k: point or cell indices of the whole image, a per array), so that
// vtkXMLImageDataWriter can also split it into pieces.
constexpr const char* kWriter = R"PY(
import sys
import numpy as np
# vtkmodules, which both python3-vtk9 and ParaView's python3-paraview provide (and only the
# modules used: ParaView's "import vtk" loads every module it has).
from vtkmodules.vtkCommonCore import vtkStringArray
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkCommonExecutionModel import vtkAlgorithm, vtkStreamingDemandDrivenPipeline
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkIOLegacy import vtkDataSetWriter, vtkPolyDataWriter, vtkStructuredPointsWriter
from vtkmodules.vtkIOXML import vtkXMLImageDataWriter, vtkXMLPolyDataWriter
from vtkmodules.util.numpy_support import numpy_to_vtk
from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase

out = sys.argv[1]
W = (2, 8, -1, 3, 4, 6)
TYPES = [("i8", np.int8, -70), ("u8", np.uint8, 100), ("i16", np.int16, -32000),
         ("u16", np.uint16, 65000), ("i32", np.int32, -2000000000),
         ("u32", np.uint32, 4000000000), ("f32", np.float32, -30.5),
         ("f64", np.float64, 2097152.125)]

def ramp(e, whole, cells):
    # i + 7j + 53k at the whole image's point (or cell) indices that extent e holds
    axes = []
    for a in range(3):
        lo, hi, wlo, whi = e[2 * a], e[2 * a + 1], whole[2 * a], whole[2 * a + 1]
        if not cells:
            axes.append(np.arange(lo - wlo, hi - wlo + 1))
        else:
            axes.append(np.arange(lo - wlo, hi - wlo) if whi > wlo else np.zeros(1, int))
    k, j, i = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return (i + 7 * j + 53 * k).ravel().astype(np.float64)

def add(data, values, name):
    a = numpy_to_vtk(values, deep=1)
    a.SetName(name)
    data.AddArray(a)

# An image source that fills any requested extent, so that writers can split it into pieces.
class Ramp(VTKPythonAlgorithmBase):
    def __init__(self, whole=W, origin=(1, 2, 3), spacing=(0.5, 1.5, 2), direction=None,
                 arrays="all"):
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=0, nOutputPorts=1,
                                        outputType="vtkImageData")
        self.whole, self.origin, self.spacing = whole, origin, spacing
        self.direction, self.arrays = direction, arrays

    def RequestInformation(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        info.Set(vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(), self.whole, 6)
        info.Set(vtkAlgorithm.CAN_PRODUCE_SUB_EXTENT(), 1)
        return 1

    def RequestData(self, request, inInfo, outInfo):
        info = outInfo.GetInformationObject(0)
        e = info.Get(vtkStreamingDemandDrivenPipeline.UPDATE_EXTENT())
        img = vtkImageData.GetData(outInfo)
        img.SetExtent(e)
        img.SetOrigin(self.origin)
        img.SetSpacing(self.spacing)
        if self.direction:
            img.SetDirectionMatrix(self.direction)
        pts, cls = ramp(e, self.whole, False), ramp(e, self.whole, True)
        pd, cd = img.GetPointData(), img.GetCellData()
        if self.arrays in ("all", "strings"):
            for name, dt, a in TYPES:
                add(pd, (a + pts).astype(dt), name)
            add(pd, (0.5 + pts).astype(np.float32), "two words")
        if self.arrays in ("all", "vel"):
            add(pd, np.stack([pts, -pts, pts], axis=1).astype(np.float32), "vel")
        if self.arrays == "all":
            add(img.GetFieldData(), np.array([2.5]), "TimeValue")  # as ParaView saves a step
            add(pd, (pts - 7).astype(np.int64), "i64")
            pd.SetActiveScalars("f32")
            add(cd, (1 + cls).astype(np.float32), "cell_f32")
            add(cd, (7 + cls).astype(np.uint16), "cell_u16")
            cd.SetActiveScalars("cell_u16")
        if self.arrays == "strings":
            s = vtkStringArray()
            s.SetName("names")
            for q in range(len(pts)):
                s.InsertNextValue("v%d" % q)
            pd.AddArray(s)
        return 1

def write(w, name):
    w.SetFileName(out + "/" + name)
    if w.Write() != 1:
        sys.exit("VTK could not write " + name)

def xml(name, src, mode="appended", encode=False, comp="zlib", header="UInt32", big=False,
        pieces=1):
    w = vtkXMLImageDataWriter()
    w.SetInputConnection(src.GetOutputPort())
    getattr(w, "SetDataModeTo" + mode.capitalize())()
    w.SetEncodeAppendedData(encode)
    getattr(w, "SetCompressorTypeTo" + {"none": "None", "zlib": "ZLib", "lz4": "LZ4",
                                         "lzma": "LZMA"}[comp])()
    w.SetBlockSize(64)  # small blocks, so that boxes span several of them
    getattr(w, "SetHeaderTypeTo" + header)()
    if big:
        w.SetByteOrderToBigEndian()
    else:
        w.SetByteOrderToLittleEndian()
    w.SetNumberOfPieces(pieces)
    write(w, name)

def legacy(name, src, binary, writer=vtkStructuredPointsWriter):
    w = writer()
    w.SetInputConnection(src.GetOutputPort())
    if binary:
        w.SetFileTypeToBinary()
    else:
        w.SetFileTypeToASCII()
    write(w, name)

main = Ramp()
xml("ascii.vti", main, mode="ascii")
for comp in ("none", "zlib"):
    for header in ("UInt32", "UInt64"):
        for big in (False, True):
            tail = "%s_%s_%s.vti" % (comp, header, "big" if big else "little")
            xml("binary_" + tail, main, "binary", False, comp, header, big)
            xml("raw_" + tail, main, "appended", False, comp, header, big)
            xml("base64_" + tail, main, "appended", True, comp, header, big)
xml("pieces.vti", main, pieces=3)
xml("pieces_ascii.vti", main, mode="ascii", pieces=4)
xml("pieces_base64.vti", main, "binary", comp="none", big=True, pieces=5)
xml("flip_direction.vti", Ramp(direction=(-1, 0, 0, 0, 1, 0, 0, 0, -1)), comp="none")
xml("flip_spacing.vti", Ramp(spacing=(0.5, -1.5, 2)), "binary")
xml("rotated.vti", Ramp(direction=(0, -1, 0, 1, 0, 0, 0, 0, 1)))
xml("lz4.vti", main, comp="lz4")
xml("lzma.vti", main, comp="lzma")
flat = Ramp(whole=(0, 6, 0, 4, 0, 0), origin=(0, 0, 0), spacing=(1, 1, 1))
xml("flat.vti", flat)
for kind in ("vel", "none", "strings"):
    xml(kind + ".vti", Ramp(arrays=kind), "binary")
    legacy(kind + ".vtk", Ramp(arrays=kind), False)
legacy("legacy_ascii.vtk", main, False)
legacy("legacy_binary.vtk", main, True)
legacy("dataset_binary.vtk", main, True, vtkDataSetWriter)
legacy("flat.vtk", flat, True)
sphere = vtkSphereSource()
w = vtkXMLPolyDataWriter()
w.SetInputConnection(sphere.GetOutputPort())
write(w, "poly.vti")
w = vtkPolyDataWriter()
w.SetInputConnection(sphere.GetOutputPort())
write(w, "poly.vtk")
)PY";

// The files the script writes into one folder, written on first use.
class VtkFiles {
 public:
  static const VtkFiles& get() {
    static const VtkFiles files;
    return files;
  }
  bool ok = false;
  std::string log;
  std::string file(const std::string& name) const { return dir_.file(name); }

 private:
  VtkFiles() {
    writeText(dir_.file("writer.py"), kWriter);
    // Debian's interpreter has the VTK Python (python3-vtk9 or python3-paraview); one earlier on
    // PATH (pyenv, conda) may not.
    const std::string python =
        std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
    const std::string command = python + " " + dir_.file("writer.py") + " " + dir_.file("") +
                                " > " + dir_.file("writer.log") + " 2>&1";
    ok = std::system(command.c_str()) == 0;
    std::ifstream in(dir_.file("writer.log"));
    log.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  TempDir dir_;
};

::testing::AssertionResult written() {
  const VtkFiles& f = VtkFiles::get();
  if (f.ok) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "VTK's Python writers could not write the test files (Debian: python3-numpy and "
            "python3-vtk9 or python3-paraview; scripts/deps --test installs them): "
         << f.log;
}
std::string vtkFile(const std::string& name) {
  return VtkFiles::get().file(name);
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
// `from` replaced once by `to`, in a copy of a file the writer wrote, saved as dir/name.
std::string edited(const TempDir& dir, const std::string& source, const std::string& name,
                   const std::string& from, const std::string& to) {
  std::string text = readText(vtkFile(source));
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' is not in " << source;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  writeText(dir.file(name), text);
  return dir.file(name);
}
// The first `bytes` bytes of a file the writer wrote.
std::string truncated(const TempDir& dir, const std::string& source, const std::string& name,
                      size_t bytes) {
  const std::string text = readText(vtkFile(source));
  writeText(dir.file(name), text.substr(0, std::min(bytes, text.size())));
  return dir.file(name);
}
// Offset of the first byte after AppendedData's '_', and of the appended array `name`.
size_t appendedStart(const std::string& source) {
  const std::string text = readText(vtkFile(source));
  return text.find('_', text.find("<AppendedData")) + 1;
}
size_t arrayStart(const std::string& source, const std::string& name) {
  const std::string text = readText(vtkFile(source));
  const size_t offset = text.find("offset=\"", text.find("Name=\"" + name + "\"")) + 8;
  return appendedStart(source) + std::stoul(text.substr(offset));
}

const Vec3i kPoints{7, 5, 3}, kCells{6, 4, 2};
const Vec3 kOrigin{2, 0.5, 11};  // Origin (1 2 3) + first extent index (2 -1 4) * Spacing
const Vec3 kSpacing{0.5, 1.5, 2};

struct Variable {
  const char* name;
  ScalarType type;
  // The ramp's first value: near the type's limits; f64's 2^21 + 1/8 is no float (25 bits) and
  // fits the 11 digits VTK's legacy ascii writer prints.
  double a;
  bool cell = false;
};
const Variable kVariables[] = {
    {"i8", ScalarType::Int8, -70},
    {"u8", ScalarType::UInt8, 100},
    {"i16", ScalarType::Int16, -32000},
    {"u16", ScalarType::UInt16, 65000},
    {"i32", ScalarType::Int32, -2000000000},
    {"u32", ScalarType::UInt32, 4000000000.0},
    {"f32", ScalarType::Float32, -30.5},
    {"f64", ScalarType::Float64, 2097152.125},
    {"two words", ScalarType::Float32, 0.5},
    {"cell_f32", ScalarType::Float32, 1, true},
    {"cell_u16", ScalarType::UInt16, 7, true},
};

// `values` (x fastest, dims d) with the axes named in `flip` reversed.
template <typename T>
std::vector<T> mirrored(const std::vector<T>& values, const Vec3i& d, Vec3i flip) {
  std::vector<T> r(values.size());
  for (int64_t k = 0; k < d.z; ++k)
    for (int64_t j = 0; j < d.y; ++j)
      for (int64_t i = 0; i < d.x; ++i) {
        const int64_t fi = flip.x ? d.x - 1 - i : i, fj = flip.y ? d.y - 1 - j : j,
                      fk = flip.z ? d.z - 1 - k : k;
        r[size_t((k * d.y + j) * d.x + i)] = values[size_t((fk * d.y + fj) * d.x + fi)];
      }
  return r;
}

// Opens `path` with --var v and checks metadata and values, whole and in awkward boxes, against
// the writer's ramp (mirrored along `flip`).
void expectVariable(const std::string& path, const Variable& v, const Vec3i& points = kPoints,
                    Vec3i flip = {0, 0, 0}) {
  SCOPED_TRACE(fileName(path) + " --var '" + v.name + "'");
  auto s = openVolume(path, {v.name, 0});
  Vec3i d = points;
  if (v.cell)
    for (int a = 0; a < 3; ++a) d[a] = std::max<int64_t>(points[a] - 1, 1);
  EXPECT_EQ(s->info().dims, d);
  EXPECT_EQ(s->info().type, v.type);
  EXPECT_EQ(s->info().centering, v.cell ? Centering::Zonal : Centering::Nodal);
  EXPECT_EQ(s->info().variable, v.name);
  visitScalarType(v.type, [&](auto zero) {
    using T = decltype(zero);
    const auto values = mirrored(ramp<T>(d, v.a), d, flip);
    EXPECT_EQ(readAll<T>(*s), values);
    for (const Box3i& b : awkwardBoxes(d)) {
      if (!Box3i{{0, 0, 0}, d}.contains(b)) continue;  // a flat image has fewer
      EXPECT_EQ(readPart<T>(*s, b), cut(values, d, b));
    }
  });
}

void expectGrid(const VolumeInfo& info, const Vec3& origin, const Vec3& spacing) {
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(info.origin[a], origin[a]) << "axis " << a;
    EXPECT_DOUBLE_EQ(info.spacing[a], spacing[a]) << "axis " << a;
  }
}

// ---- XML image data (.vti) ----

std::vector<std::string> encodedFiles() {
  std::vector<std::string> names = {"ascii.vti"};
  for (std::string layout : {"binary_", "raw_", "base64_"})
    for (std::string comp : {"none_", "zlib_"})
      for (std::string header : {"UInt32_", "UInt64_"})
        for (std::string order : {"little", "big"})
          names.push_back(layout + comp + header + order + ".vti");
  return names;
}

TEST(VtkXml, EveryEncodingGivesEveryTypeWholeAndInBoxes) {
  ASSERT_TRUE(written());
  for (const std::string& name : encodedFiles())
    for (const Variable& v : kVariables) expectVariable(vtkFile(name), v);
}

TEST(VtkXml, FormatNamesSayTheEncoding) {
  ASSERT_TRUE(written());
  const std::vector<std::pair<std::string, std::string>> names = {
      {"ascii.vti", "vti (ascii)"},  // zlib is named in its header, but ascii data ignore it
      {"binary_none_UInt32_little.vti", "vti (binary)"},
      {"binary_zlib_UInt64_big.vti", "vti (binary, zlib)"},
      {"raw_none_UInt64_big.vti", "vti (appended raw)"},
      {"raw_zlib_UInt32_little.vti", "vti (appended raw, zlib)"},
      {"base64_none_UInt32_big.vti", "vti (appended base64)"},
      {"base64_zlib_UInt64_little.vti", "vti (appended base64, zlib)"},
  };
  for (const auto& [file, format] : names)
    EXPECT_EQ(openVolume(vtkFile(file))->formatName(), format);
}

TEST(VtkXml, MetadataComesFromTheImageData) {
  ASSERT_TRUE(written());
  for (std::string name :
       {"ascii.vti", "raw_zlib_UInt64_big.vti", "base64_none_UInt32_little.vti"}) {
    SCOPED_TRACE(name);
    auto s = openVolume(vtkFile(name));
    const VolumeInfo& info = s->info();
    // One-component arrays of the types brickray reads, point data first; the 3-component
    // "vel" and the Int64 "i64" are not variables. The default is PointData's Scalars.
    EXPECT_EQ(info.variables,
              (std::vector<std::string>{"i8", "u8", "i16", "u16", "i32", "u32", "f32", "f64",
                                        "two words", "cell_f32", "cell_u16"}));
    EXPECT_EQ(info.variable, "f32");
    EXPECT_EQ(info.type, ScalarType::Float32);
    EXPECT_EQ(info.dims, kPoints);
    EXPECT_EQ(info.centering, Centering::Nodal);
    expectGrid(info, kOrigin, kSpacing);
    EXPECT_EQ(info.timeSteps, 1);                          // one .vti is one time step
    EXPECT_EQ(s->timeValues(), std::vector<double>{2.5});  // the FieldData array TimeValue
    EXPECT_TRUE(openVolume(vtkFile("strings.vti"))->timeValues().empty());
    // Cell data: one value fewer per axis, over the same domain.
    auto c = openVolume(vtkFile(name), {"cell_u16", 0});
    EXPECT_EQ(c->info().dims, kCells);
    expectGrid(c->info(), kOrigin, kSpacing);
    EXPECT_DOUBLE_EQ(c->info().domain().hi.x, info.domain().hi.x);
    EXPECT_DOUBLE_EQ(c->info().domain().hi.z, 15.0);
  }
}

TEST(VtkXml, BoxesReadInAnyOrder) {
  // Text is parsed forward and zlib blocks are cached: going back must not change a value.
  ASSERT_TRUE(written());
  for (std::string name : {"ascii.vti", "raw_zlib_UInt32_little.vti", "base64_zlib_UInt64_big.vti",
                           "base64_none_UInt32_little.vti"}) {
    auto s = openVolume(vtkFile(name), {"f64", 0});
    const auto values = ramp<double>(kPoints, 2097152.125);
    for (int64_t n = kPoints.product() - 1; n >= 0; n -= 4) {
      const Box3i b{{n % 7, n / 7 % 5, n / 35}, {n % 7 + 1, n / 7 % 5 + 1, n / 35 + 1}};
      EXPECT_EQ(readPart<double>(*s, b), cut(values, kPoints, b)) << name << " value " << n;
    }
  }
}

TEST(VtkXml, PiecesAreAssembledByTheirExtents) {
  // 3, 4 and 5 pieces (some one point thick) with shared faces, as VTK splits an extent.
  ASSERT_TRUE(written());
  for (std::string name : {"pieces.vti", "pieces_ascii.vti", "pieces_base64.vti"}) {
    EXPECT_EQ(openVolume(vtkFile(name))->info().variable, "f32");
    for (const Variable& v : kVariables) expectVariable(vtkFile(name), v);
  }
}

TEST(VtkXml, NegativeDirectionsAndSpacingsFlipAxes) {
  // Point (i,j,k) of the extent lies at Origin + Direction * (ijk * Spacing); a flipped axis is
  // read backwards so that positions grow with the index.
  ASSERT_TRUE(written());
  for (const Variable& v : kVariables) {
    expectVariable(vtkFile("flip_direction.vti"), v, kPoints, {1, 0, 1});
    expectVariable(vtkFile("flip_spacing.vti"), v, kPoints, {0, 1, 0});
  }
  expectGrid(openVolume(vtkFile("flip_direction.vti"))->info(), {1 - 0.5 * 8, 0.5, 3 - 2 * 6},
             kSpacing);
  expectGrid(openVolume(vtkFile("flip_spacing.vti"))->info(), {2, 2 - 1.5 * 3, 11}, kSpacing);
  expectGrid(openVolume(vtkFile("flip_spacing.vti"), {"cell_f32", 0})->info(), {2, -2.5, 11},
             kSpacing);
}

TEST(VtkXml, FlatImagesHaveOneCellAcrossTheFlatAxis) {
  ASSERT_TRUE(written());
  for (const Variable& v : kVariables) expectVariable(vtkFile("flat.vti"), v, {7, 5, 1});
  EXPECT_EQ(openVolume(vtkFile("flat.vti"), {"cell_f32", 0})->info().dims, (Vec3i{6, 4, 1}));
}

TEST(VtkXml, StringArraysAreNotVariables) {
  ASSERT_TRUE(written());
  auto s = openVolume(vtkFile("strings.vti"));
  EXPECT_EQ(s->info().variable, "i8");  // no active Scalars: the first array
  EXPECT_EQ(std::count(s->info().variables.begin(), s->info().variables.end(), "names"), 0);
}

TEST(VtkXml, RefusesWhatVtkWroteButBrickrayDoesNotRead) {
  ASSERT_TRUE(written());
  struct Bad {
    std::string file;
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {"lz4.vti", {"vtkLZ4DataCompressor", "SetCompressorTypeToZLib()"}},
      {"lzma.vti", {"vtkLZMADataCompressor"}},
      {"poly.vti", {"holds VTK PolyData data", "ImageData (.vti) only"}},
      {"rotated.vti", {"Direction '0 -1 0 1 0 0 0 0 1'", "not axis-aligned"}},
      {"vel.vti", {"no one-component array", "'vel': it has 3 components"}},
      {"none.vti", {"no PointData or CellData array"}},
  };
  for (const Bad& b : cases) {
    auto needles = b.needles;
    needles.push_back(b.file);
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(vtkFile(b.file)); }, needles)) << b.file;
  }
  const std::string path = vtkFile("raw_zlib_UInt32_little.vti");
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"vel", 0});
      },
      {"array 'vel'", "cannot read it", "3 components"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"i64", 0});
      },
      {"array 'i64'", "its type Int64 is not one brickray reads"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"rho", 0});
      },
      {"no variable 'rho'", "i8, u8"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"", 1});
      },
      {"1 time step (0)", "time step 1"}));
}

TEST(VtkXml, RefusesCutAndEditedFiles) {
  ASSERT_TRUE(written());
  TempDir dir;
  struct Bad {
    std::string what, path;
    std::vector<std::string> needles;
    std::string variable = "";
  };
  const std::string raw = "raw_none_UInt32_little.vti", zlib = "raw_zlib_UInt32_little.vti";
  const std::string b64 = "base64_zlib_UInt32_little.vti";
  const std::string head = "header_type=\"UInt32\"";
  // The first 4-byte word of the i8 array's header: its byte count, or its block count.
  std::string wrongCount = readText(vtkFile(raw)), wrongBlocks = readText(vtkFile(zlib));
  wrongCount[arrayStart(raw, "i8")] += 1;
  wrongBlocks[arrayStart(zlib, "i8")] += 1;
  writeText(dir.file("count.vti"), wrongCount);
  writeText(dir.file("blocks.vti"), wrongBlocks);
  const std::vector<Bad> cases = {
      {"raw cut",
       truncated(dir, raw, "raw.vti", arrayStart(raw, "i8") + 50),
       {"PointData array 'i8' of Piece 0 needs 109 bytes", "holds 50 (the file is truncated)"},
       "i8"},
      {"raw cut early",
       truncated(dir, raw, "raw2.vti", arrayStart(raw, "i8") + 50),
       {"array 'f32' of Piece 0 starts past the end of the file"}},
      {"zlib cut",
       truncated(dir, zlib, "zlib.vti", arrayStart(zlib, "i8") + 50),
       {"truncated"},
       "i8"},
      {"base64 cut",
       truncated(dir, b64, "b64.vti", arrayStart(b64, "i8") + 50),
       {"base64 characters", "truncated"},
       "i8"},
      {"inline cut",
       truncated(dir, "binary_none_UInt32_little.vti", "inline.vti", 3000),
       {"not well-formed", "line"}},
      {"not xml",
       edited(dir, "ascii.vti", "text.vti", "<VTKFile", "\x01\x02<VTKFile"),
       {"not well-formed"}},
      {"header type",
       edited(dir, raw, "ht.vti", head, "header_type=\"UInt16\""),
       {"header_type is 'UInt16'", "UInt32 or UInt64"}},
      {"byte order",
       edited(dir, raw, "bo.vti", "LittleEndian", "MiddleEndian"),
       {"byte_order is 'MiddleEndian'"}},
      {"version",
       edited(dir, raw, "v.vti", "version=\"0.1\"", "version=\"3.0\""),
       {"version is '3.0'", "0.1 to 2.x"}},
      {"compressor",
       edited(dir, zlib, "c.vti", "vtkZLibDataCompressor", "vtkZstdCompressor"),
       {"compressor 'vtkZstdCompressor' is unknown"}},
      {"encoding",
       edited(dir, raw, "e.vti", "encoding=\"raw\"", "encoding=\"hex\""),
       {"AppendedData encoding is 'hex'"}},
      {"underscore", edited(dir, raw, "u.vti", "\n   _", "\n   #"), {"does not start with '_'"}},
      {"byte count",
       dir.file("count.vti"),
       {"array 'i8' of Piece 0 holds 106 bytes", "needs 105"},
       "i8"},
      {"block count",
       dir.file("blocks.vti"),
       {"zlib header 3 blocks of 64 bytes", "105 bytes"},
       "i8"},
      {"ascii count",
       edited(dir, "ascii.vti", "few.vti", " 109.5\n", "\n"),
       {"array 'f32' of Piece 0 has 104 ascii values", "105"}},
      {"tuples",
       edited(dir, "ascii.vti", "tuples.vti", "Name=\"f32\"", "Name=\"f32\" NumberOfTuples=\"7\""),
       {"NumberOfTuples 7", "holds 105"}},
      {"format",
       edited(dir, "ascii.vti", "fmt.vti", "Name=\"f32\" format=\"ascii\"",
              "Name=\"f32\" format=\"hex\""),
       {"format 'hex'"}},
      {"whitespace",
       edited(dir, "binary_none_UInt32_little.vti", "ws.vti", "pAEAAAAA9MEA", "pAEA AAAA9MEA"),
       {"white space inside its base64 data"}},
      {"spacing",
       edited(dir, raw, "sp.vti", "Spacing=\"0.5 1.5 2\"", "Spacing=\"0.5 0 2\""),
       {"Spacing has a zero"}},
      {"extent",
       edited(dir, raw, "ext.vti", "WholeExtent=\"2 8", "WholeExtent=\"2 x"),
       {"WholeExtent is '2 x -1 3 4 6'", "6 numbers"}},
      {"piece outside",
       edited(dir, raw, "out.vti", "Piece Extent=\"2 8", "Piece Extent=\"2 9"),
       {"Piece 0 Extent '2 9 -1 3 4 6' lies outside"}},
  };
  for (const Bad& b : cases) {
    auto needles = b.needles;
    needles.push_back(fileName(b.path));
    EXPECT_TRUE(throwsWith<InputError>(
        [&] {
          openVolume(b.path, {b.variable, 0});
        },
        needles))
        << b.what;
  }
}

TEST(VtkXml, DamagedDataFailWhenRead) {
  // Errors that lie in the values themselves are found by the read that decodes them.
  ASSERT_TRUE(written());
  TempDir dir;
  const std::string zlib = "raw_zlib_UInt32_little.vti";
  std::string bytes = readText(vtkFile(zlib));
  // Inside the f32 array's blocks: after its header of 3 + 7 words (420 bytes in 64-byte blocks).
  const size_t f32 = arrayStart(zlib, "f32") + 40;
  for (size_t i = f32; i < f32 + 40; ++i) bytes[i] = char(bytes[i] ^ 0x5a);
  writeText(dir.file("zlib.vti"), bytes);
  const std::string b64 =
      edited(dir, "binary_none_UInt32_little.vti", "b64.vti", "pAEAAAAA9MEA", "pAEAAAAA9M!A");
  const std::string text = edited(dir, "ascii.vti", "text.vti", " 109.5\n", " 10x.5\n");
  for (const auto& [path, needle] : std::vector<std::pair<std::string, std::string>>{
           {dir.file("zlib.vti"), "array 'f32' of Piece 0: its zlib block 0 is damaged"},
           {b64, "array 'f32' of Piece 0: its base64 data have the invalid character '!'"},
           {text, "'10x.5', which is not a float32"}}) {
    auto s = openVolume(path);
    EXPECT_TRUE(throwsWith<InputError>([&] { readAll<float>(*s); }, {fileName(path), needle}));
  }
}

// Every reader's verdict on a damaged file is a value or an InputError / UsageError: never a
// crash, an internal error or a hang. Files of each encoding with random bytes overwritten or
// cut at a random length (a fixed seed, so that a failure repeats).
void expectOnlyInputErrors(const std::vector<std::string>& names) {
  TempDir dir;
  uint64_t seed = 20240607;
  auto random = [&] {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return size_t(seed >> 33);
  };
  for (const std::string& name : names) {
    const std::string text = readText(vtkFile(name));
    for (int m = 0; m < 30; ++m) {
      std::string t = text;
      if (m % 5 == 0) {
        t.resize(random() % t.size());
      } else {
        for (int k = 0, n = 1 + int(random() % 4); k < n; ++k)
          t[random() % t.size()] = char(random());
      }
      const std::string path = dir.file("damaged" + name.substr(name.size() - 4));
      writeText(path, t);
      for (const char* variable : {"", "i16", "cell_f32"}) {
        try {
          auto s = openVolume(path, {variable, 0});
          const Vec3i d = s->info().dims;
          std::vector<char> values(size_t(d.product()) * scalarSize(s->info().type));
          s->read({{0, 0, 0}, d}, values.data());
          s->read({{d.x / 2, d.y / 3, d.z / 2}, d}, values.data());
        } catch (const Error&) {
        } catch (const std::exception& e) {
          ADD_FAILURE() << name << " damaged (" << m << ") threw " << e.what();
        }
      }
    }
  }
}

TEST(VtkXml, DamagedFilesGiveValuesOrInputErrors) {
  ASSERT_TRUE(written());
  expectOnlyInputErrors({"ascii.vti", "binary_zlib_UInt64_big.vti", "raw_none_UInt32_little.vti",
                         "raw_zlib_UInt32_big.vti", "base64_zlib_UInt32_little.vti",
                         "base64_none_UInt64_big.vti", "pieces.vti", "flip_direction.vti"});
}

// A small ascii .vti written here, for the header checks VTK's writers cannot produce.
std::string handVti(const TempDir& dir, const std::string& name, const std::string& body) {
  writeText(dir.file(name),
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\">\n" + body +
                "\n</VTKFile>\n");
  return dir.file(name);
}
std::string asciiPiece(const std::string& extent, const std::string& values) {
  return "<Piece Extent=\"" + extent +
         "\"><PointData><DataArray type=\"Int16\" Name=\"v\" format=\"ascii\">" + values +
         "</DataArray></PointData></Piece>\n";
}

TEST(VtkXml, HandWrittenHeadersAreChecked) {
  TempDir dir;
  const std::string image = "<ImageData WholeExtent=\"0 2 0 1 0 0\">\n", end = "</ImageData>";
  // Two pieces sharing the face x = 1: read as one 3x2x1 image.
  auto two = openVolume(handVti(
      dir, "two.vti",
      image + asciiPiece("0 1 0 1 0 0", "0 1 3 4") + asciiPiece("1 2 0 1 0 0", "1 2 4 5") + end));
  EXPECT_EQ(readAll<int16_t>(*two), (std::vector<int16_t>{0, 1, 2, 3, 4, 5}));
  expectGrid(two->info(), {0, 0, 0}, {1, 1, 1});
  EXPECT_EQ(two->formatName(), "vti (ascii)");

  struct Bad {
    std::string what, path;
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {"gap",
       handVti(dir, "gap.vti", image + asciiPiece("0 1 0 1 0 0", "0 1 3 4") + end),
       {"Pieces do not cover its WholeExtent '0 2 0 1 0 0'"}},
      {"no piece", handVti(dir, "none.vti", image + end), {"ImageData has no Piece"}},
      {"no image", handVti(dir, "noimg.vti", "<Other/>"), {"has no ImageData element"}},
      {"no extent", handVti(dir, "noext.vti", "<ImageData>" + end), {"WholeExtent is ''"}},
      {"few values",
       handVti(dir, "few.vti", image + asciiPiece("0 2 0 1 0 0", "1 2 3") + end),
       {"array 'v' of Piece 0 has 3 ascii values, but its piece has 6"}},
      {"appended missing",
       handVti(dir, "app.vti",
               image +
                   "<Piece Extent=\"0 2 0 1 0 0\"><PointData><DataArray type=\"UInt8\" "
                   "Name=\"v\" format=\"appended\" offset=\"0\"/></PointData></Piece>" +
                   end),
       {"is appended, but the file has no AppendedData"}},
      {"direction",
       handVti(dir, "dir.vti",
               "<ImageData WholeExtent=\"0 2 0 1 0 0\" Direction=\"1 0 0\">" +
                   asciiPiece("0 2 0 1 0 0", "0 1 2 3 4 5") + end),
       {"Direction is '1 0 0' but must be 9 numbers"}},
      {"two images",
       handVti(dir, "two_img.vti", image + end + image + end),
       {"two ImageData elements"}},
  };
  for (const Bad& b : cases)
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(b.path); }, b.needles)) << b.what;
  writeText(dir.file("root.vti"), "<?xml version=\"1.0\"?>\n<Image type=\"ImageData\"/>\n");
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("root.vti")); },
                                     {"root element is <Image>", "not a VTK XML file"}));
  EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(dir.file("missing.vti")); },
                                     {"Cannot open", "missing.vti"}));
}

// 4096 pieces whose x cuts differ from row to row (a brick wall: no grid of cuts is shared), so
// a coverage check over the grid of all cuts would test 4096 x 64 cells against 4096 pieces.
// Opening assembles them; a hole among them is still a gap (rows share their boundary points, so
// it takes a piece of two neighbouring rows).
TEST(VtkXml, ManyPiecesOpenAndGapsAmongThemAreRefused) {
  TempDir dir;
  constexpr int kRows = 64, kPerRow = 64, kWidth = kRows * kPerRow;  // points 0 .. kWidth
  auto value = [](int x, int y) { return (x + 3 * y) % 1000; };
  auto piece = [&](int x0, int x1, int y) {
    std::string v;
    for (int j = y; j <= y + 1; ++j)
      for (int i = x0; i <= x1; ++i) v += std::to_string(value(i, j)) + " ";
    return asciiPiece(std::to_string(x0) + " " + std::to_string(x1) + " " + std::to_string(y) +
                          " " + std::to_string(y + 1) + " 0 0",
                      v);
  };
  const std::string image = "<ImageData WholeExtent=\"0 " + std::to_string(kWidth) + " 0 " +
                            std::to_string(kRows) + " 0 0\">\n";
  std::string all, gap;
  for (int r = 0; r < kRows; ++r) {
    int x0 = 0;
    for (int k = 1; k <= kPerRow; ++k) {
      const int x1 = k == kPerRow ? kWidth : k * kPerRow + r - kRows / 2;
      const std::string p = piece(x0, x1, r);
      all += p;
      if (!((r == 16 || r == 17) && k == 33)) gap += p;  // row 17's points lose both pieces
      x0 = x1;
    }
  }
  auto s = openVolume(handVti(dir, "wall.vti", image + all + "</ImageData>"));
  EXPECT_EQ(s->info().dims, (Vec3i{kWidth + 1, kRows + 1, 1}));
  const auto got = readAll<int16_t>(*s);
  size_t wrong = 0;
  for (int y = 0; y <= kRows; ++y)
    for (int x = 0; x <= kWidth; ++x)
      wrong += got[size_t(y * (kWidth + 1) + x)] != value(x, y) ? 1 : 0;
  EXPECT_EQ(wrong, 0u);
  EXPECT_TRUE(throwsWith<InputError>(
      [&] { openVolume(handVti(dir, "gap.vti", image + gap + "</ImageData>")); },
      {"Pieces do not cover its WholeExtent"}));
}

// ---- Legacy .vtk STRUCTURED_POINTS ----

TEST(VtkLegacy, AsciiAndBinaryGiveEveryTypeWholeAndInBoxes) {
  ASSERT_TRUE(written());
  for (std::string name : {"legacy_ascii.vtk", "legacy_binary.vtk", "dataset_binary.vtk"})
    for (const Variable& v : kVariables) expectVariable(vtkFile(name), v);
  for (const Variable& v : kVariables) expectVariable(vtkFile("flat.vtk"), v, {7, 5, 1});
}

TEST(VtkLegacy, MetadataComesFromTheHeader) {
  ASSERT_TRUE(written());
  for (std::string name : {"legacy_ascii.vtk", "legacy_binary.vtk"}) {
    SCOPED_TRACE(name);
    auto s = openVolume(vtkFile(name));
    const VolumeInfo& info = s->info();
    // SCALARS, then FIELD arrays of one component ("two%20words" decoded); point data first,
    // though VTK writes CELL_DATA first. VECTORS-like "vel" and the 64-bit "i64" are skipped.
    EXPECT_EQ(info.variables,
              (std::vector<std::string>{"f32", "i8", "u8", "i16", "u16", "i32", "u32", "f64",
                                        "two words", "cell_u16", "cell_f32"}));
    EXPECT_EQ(info.variable, "f32");
    EXPECT_EQ(info.dims, kPoints);
    expectGrid(info, kOrigin, kSpacing);
    EXPECT_EQ(info.timeSteps, 1);
    EXPECT_EQ(s->timeValues(), std::vector<double>{2.5});  // the dataset's FIELD TimeValue
    EXPECT_EQ(s->formatName(),
              name == "legacy_ascii.vtk" ? "vtk legacy (ascii)" : "vtk legacy (binary)");
    auto c = openVolume(vtkFile(name), {"cell_f32", 0});
    EXPECT_EQ(c->info().dims, kCells);
    expectGrid(c->info(), kOrigin, kSpacing);
  }
  // Values are read again from the start when a box lies before the last one.
  auto s = openVolume(vtkFile("legacy_ascii.vtk"), {"i32", 0});
  const auto values = ramp<int32_t>(kPoints, -2000000000);
  for (int64_t n = kPoints.product() - 1; n >= 0; n -= 3) {
    const Box3i b{{n % 7, n / 7 % 5, n / 35}, {n % 7 + 1, n / 7 % 5 + 1, n / 35 + 1}};
    EXPECT_EQ(readPart<int32_t>(*s, b), cut(values, kPoints, b)) << n;
  }
}

TEST(VtkLegacy, DamagedFilesGiveValuesOrInputErrors) {
  ASSERT_TRUE(written());
  expectOnlyInputErrors({"legacy_ascii.vtk", "legacy_binary.vtk", "flat.vtk"});
}

TEST(VtkLegacy, ExtentAndAspectRatioAreRead) {
  TempDir dir;
  writeText(dir.file("e.vtk"),
            "# vtk DataFile Version 2.0\nhand written\nascii\nDATASET STRUCTURED_POINTS\n"
            "EXTENT 1 3 0 1 0 0\nASPECT_RATIO 2 1 1\nORIGIN 0 0 5\nPOINT_DATA 6\n"
            "SCALARS v short 1\nLOOKUP_TABLE default\n1 2 3\n4 5 -6\n");
  auto s = openVolume(dir.file("e.vtk"));
  EXPECT_EQ(s->info().dims, (Vec3i{3, 2, 1}));
  expectGrid(s->info(), {2, 0, 5}, {2, 1, 1});
  EXPECT_EQ(readAll<int16_t>(*s), (std::vector<int16_t>{1, 2, 3, 4, 5, -6}));
}

TEST(VtkLegacy, RefusesWhatVtkWroteButBrickrayDoesNotRead) {
  ASSERT_TRUE(written());
  struct Bad {
    std::string file;
    std::vector<std::string> needles;
  };
  const std::vector<Bad> cases = {
      {"poly.vtk", {"DATASET is POLYDATA", "STRUCTURED_POINTS (image data) only"}},
      {"strings.vtk", {"array 'names' holds string values", "cannot skip"}},
      {"none.vtk", {"no POINT_DATA or CELL_DATA arrays"}},
      {"vel.vtk", {"no array of one value per point or cell", "'vel': it has 3 components"}},
  };
  for (const Bad& b : cases) {
    auto needles = b.needles;
    needles.push_back(b.file);
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(vtkFile(b.file)); }, needles)) << b.file;
  }
  const std::string path = vtkFile("legacy_binary.vtk");
  EXPECT_TRUE(throwsWith<UsageError>([&] { openVolume(path, {"vel", 0}); }, {"3 components"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"i64", 0});
      },
      {"its type vtktypeint64 is not one brickray reads"}));
  EXPECT_TRUE(throwsWith<UsageError>(
      [&] {
        openVolume(path, {"rho", 0});
      },
      {"no variable 'rho'", "f32, i8"}));
  EXPECT_TRUE(throwsWith<UsageError>([&] { openVolume(path, {"", 2}); }, {"time step 2"}));
}

TEST(VtkLegacy, RefusesCutAndEditedFiles) {
  ASSERT_TRUE(written());
  TempDir dir;
  struct Bad {
    std::string what, path;
    std::vector<std::string> needles;
  };
  const std::string ascii = "legacy_ascii.vtk", binary = "legacy_binary.vtk";
  const size_t size = readText(vtkFile(binary)).size();
  const std::vector<Bad> cases = {
      {"binary cut",
       truncated(dir, binary, "cut.vtk", size - 100),
       {"bytes", "(the file is truncated)"}},
      {"ascii cut",
       truncated(dir, ascii, "cut_a.vtk", readText(vtkFile(ascii)).size() / 2),
       {"ends after", "(the file is truncated)"}},
      {"magic",
       edited(dir, ascii, "m.vtk", "# vtk DataFile", "# VTX DataFile"),
       {"not a legacy VTK file"}},
      {"mode", edited(dir, ascii, "mode.vtk", "\nASCII\n", "\nTEXT\n"), {"third line says 'TEXT'"}},
      {"count",
       edited(dir, binary, "n.vtk", "POINT_DATA 105", "POINT_DATA 104"),
       {"POINT_DATA says 104 values", "DIMENSIONS 7x5x3 give 105 points"}},
      {"cells",
       edited(dir, binary, "c.vtk", "CELL_DATA 48", "CELL_DATA 105"),
       {"CELL_DATA says 105 values", "give 48 cells"}},
      {"lookup",
       edited(dir, ascii, "lut.vtk", "SCALARS f32 float\nLOOKUP_TABLE default",
              "SCALARS f32 float"),
       {"SCALARS 'f32' has '-30.5' where 1 to 4 components belong"}},
      {"lookup 2",
       edited(dir, ascii, "lut2.vtk", "SCALARS cell_u16 unsigned_short\nLOOKUP_TABLE default",
              "SCALARS cell_u16 unsigned_short 1\nLOOKUP default"),
       {"SCALARS 'cell_u16' has no LOOKUP_TABLE line"}},
      {"keyword",
       edited(dir, ascii, "kw.vtk", "FIELD FieldData 1\ncell_f32", "PLANES FieldData 1\ncell_f32"),
       {"CELL_DATA has the unknown keyword 'PLANES'"}},
      {"header keyword",
       edited(dir, ascii, "hk.vtk", "SPACING", "SPACINGS"),
       {"unknown keyword 'SPACINGS'"}},
      {"dimensions",
       edited(dir, ascii, "d.vtk", "DIMENSIONS 7 5 3", "DIMENSIONS 7 0 3"),
       {"DIMENSIONS has '0' where an integer of at least 1 belongs"}},
      {"spacing",
       edited(dir, ascii, "s.vtk", "SPACING 0.5 1.5 2", "SPACING 0.5 -1.5 2"),
       {"SPACING has '-1.5' where a positive number belongs"}},
      {"type",
       edited(dir, ascii, "t.vtk", "SCALARS f32 float", "SCALARS f32 quad"),
       {"array 'f32' has the unknown type 'quad'"}},
      {"fewer values",
       edited(dir, ascii, "few.vtk", " 109.5 \n", " \n"),
       {"value 104 of its array 'f32' is 'METADATA'", "fewer values than its header says"}},
      {"dataset",
       edited(dir, ascii, "ds.vtk", "DATASET STRUCTURED_POINTS", "FIELD x 0"),
       {"holds no DATASET"}},
  };
  for (const Bad& b : cases) {
    auto needles = b.needles;
    needles.push_back(fileName(b.path));
    EXPECT_TRUE(throwsWith<InputError>([&] { openVolume(b.path); }, needles)) << b.what;
  }
  // A value that is not a number is found when it is read.
  auto s = openVolume(edited(dir, ascii, "x.vtk", " 109.5 \n", " 10x.5 \n"));
  EXPECT_TRUE(throwsWith<InputError>([&] { readAll<float>(*s); },
                                     {"x.vtk", "array 'f32'", "'10x.5', which is not a float32"}));
}

}  // namespace
}  // namespace br::test
