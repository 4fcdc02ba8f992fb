// NIfTI-1 single files (.nii, and .nii.gz streamed with zlib), 3-D and 4-D. Voxel values are
// samples at voxel centres, so the grid is nodal with spacing |pixdim| and origin at voxel 0's
// centre; orientation matrices are honoured only when they are axis-aligned with positive axes
// (see docs/formats.md), because a brick grid is axis-aligned in index order.
#include <nifti1.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

static_assert(sizeof(nifti_1_header) == 348, "nifti1.h must describe the 348-byte header");

template <typename T>
void swapField(T& v) {
  swapBytes(&v, 1, sizeof(T));
}

// Swaps every numeric field this reader uses (the rest stay as they are).
void swapHeader(nifti_1_header& h) {
  swapField(h.sizeof_hdr);
  swapBytes(h.dim, 8, sizeof(short));
  swapField(h.datatype);
  swapField(h.bitpix);
  swapBytes(h.pixdim, 8, sizeof(float));
  swapField(h.vox_offset);
  swapField(h.scl_slope);
  swapField(h.scl_inter);
  swapField(h.qform_code);
  swapField(h.sform_code);
  swapField(h.quatern_b);
  swapField(h.quatern_c);
  swapField(h.quatern_d);
  swapField(h.qoffset_x);
  swapField(h.qoffset_y);
  swapField(h.qoffset_z);
  swapBytes(h.srow_x, 4, sizeof(float));
  swapBytes(h.srow_y, 4, sizeof(float));
  swapBytes(h.srow_z, 4, sizeof(float));
}

std::optional<ScalarType> niftiType(int datatype) {
  switch (datatype) {
    case DT_UINT8:
      return ScalarType::UInt8;
    case DT_INT8:
      return ScalarType::Int8;
    case DT_INT16:
      return ScalarType::Int16;
    case DT_UINT16:
      return ScalarType::UInt16;
    case DT_INT32:
      return ScalarType::Int32;
    case DT_UINT32:
      return ScalarType::UInt32;
    case DT_FLOAT32:
      return ScalarType::Float32;
    case DT_FLOAT64:
      return ScalarType::Float64;
    default:
      return std::nullopt;
  }
}

const char* niftiTypeName(int datatype) {
  switch (datatype) {
    case DT_BINARY:
      return "binary (1 bit)";
    case DT_COMPLEX64:
      return "complex64";
    case DT_COMPLEX128:
      return "complex128";
    case DT_COMPLEX256:
      return "complex256";
    case DT_RGB24:
      return "RGB24";
    case DT_RGBA32:
      return "RGBA32";
    case DT_INT64:
      return "int64";
    case DT_UINT64:
      return "uint64";
    case DT_FLOAT128:
      return "float128";
    default:
      return "unknown";
  }
}

// Origin of voxel 0: the sform's or qform's translation when that transform is a pure
// axis-aligned scaling with positive axes (then origin + i * spacing is exact), else 0.
// The sform is tried first, as nibabel does.
Vec3 niftiOrigin(const nifti_1_header& h) {
  auto small = [](double v) { return std::fabs(v) < 1e-6; };
  if (h.sform_code > 0) {
    const float* rows[3] = {h.srow_x, h.srow_y, h.srow_z};
    bool aligned = true;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        aligned = aligned && (r == c ? rows[r][c] > 0 : small(rows[r][c]));
    if (aligned && std::isfinite(h.srow_x[3]) && std::isfinite(h.srow_y[3]) &&
        std::isfinite(h.srow_z[3]))
      return {h.srow_x[3], h.srow_y[3], h.srow_z[3]};
  }
  if (h.qform_code > 0 && small(h.quatern_b) && small(h.quatern_c) && small(h.quatern_d) &&
      h.pixdim[0] >= 0 && h.pixdim[1] > 0 && h.pixdim[2] > 0 && h.pixdim[3] > 0 &&
      std::isfinite(h.qoffset_x) && std::isfinite(h.qoffset_y) && std::isfinite(h.qoffset_z))
    return {h.qoffset_x, h.qoffset_y, h.qoffset_z};
  return {0, 0, 0};
}

// Seconds per unit of pixdim[4], from the time bits of xyzt_units (1 when unspecified).
double secondsPerTimeUnit(char xyztUnits) {
  switch (xyztUnits & 0x38) {
    case NIFTI_UNITS_MSEC:
      return 1e-3;
    case NIFTI_UNITS_USEC:
      return 1e-6;
    default:
      return 1.0;
  }
}

class NiftiSource final : public VolumeSource {
 public:
  NiftiSource(std::unique_ptr<ByteFile> file, bool gzip, const VolumeInfo& info,
              const ArrayLayout& layout, std::vector<double> time)
      : file_(std::move(file)), gzip_(gzip), info_(info), layout_(layout), time_(std::move(time)) {}
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override { return gzip_ ? "nifti-1 (gzip)" : "nifti-1"; }
  std::vector<double> timeValues() const override { return time_; }
  void read(const Box3i& box, void* dst) override { readBox(*file_, layout_, box, dst); }

 private:
  std::unique_ptr<ByteFile> file_;
  bool gzip_;
  VolumeInfo info_;
  ArrayLayout layout_;  // offset already points at the time step being read
  std::vector<double> time_;
};

// Refusals name the file: one sentence, as InputError.
[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw InputError("The NIfTI file '" + path + "' cannot be used: " + why + ".");
}

// The file, through zlib when it starts with the gzip signature.
struct NiftiFile {
  std::unique_ptr<ByteFile> file;
  bool gzip = false;
  int64_t plainSize = 0;  // bytes on disk (compressed when gzip)
};

NiftiFile openNiftiFile(const std::string& path) {
  auto plain = std::make_unique<PlainFile>(path);
  unsigned char magic[2] = {0, 0};
  NiftiFile f;
  f.gzip = plain->readUpTo(0, magic, 2) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
  f.plainSize = plain->size();
  if (f.gzip)
    f.file = std::make_unique<GzipFile>(path);
  else
    f.file = std::move(plain);
  return f;
}

// The 348-byte header in host byte order; `swap` says whether the file's is the other one.
nifti_1_header readNiftiHeader(const std::string& path, const NiftiFile& f, bool& swap) {
  nifti_1_header h;
  std::memset(&h, 0, sizeof h);
  const int64_t got = f.file->readUpTo(0, &h, sizeof h);
  if (got < int64_t(sizeof h))
    refuse(path, "it has " + std::to_string(got) + " bytes" +
                     (f.gzip ? " after decompression" : "") +
                     ", fewer than the 348 of a NIfTI-1 header");
  // sizeof_hdr is 348 in the writer's byte order: it tells the byte order of the whole file.
  swap = false;
  if (h.sizeof_hdr != 348) {
    int32_t s = h.sizeof_hdr;
    swapField(s);
    if (s == 348) {
      swap = true;
      swapHeader(h);
    } else if (h.sizeof_hdr == 540 || s == 540) {
      refuse(path, "it is a NIfTI-2 file, and brickray reads NIfTI-1 only");
    } else {
      refuse(path, "its sizeof_hdr is " + std::to_string(h.sizeof_hdr) +
                       ", not 348, so it is not a NIfTI-1 file");
    }
  }
  if (std::memcmp(h.magic, "ni1", 4) == 0)
    refuse(path,
           "it is the header of a .hdr/.img pair (magic \"ni1\"); convert it to one .nii file");
  if (std::memcmp(h.magic, "n+1", 4) != 0) refuse(path, "its magic is not \"n+1\"");
  return h;
}

// The grid and values the header describes: dims, time steps, type, spacing, origin, scaling.
VolumeInfo describeNifti(const std::string& path, const nifti_1_header& h) {
  const int rank = h.dim[0];
  if (rank != 3 && rank != 4)
    refuse(path, "it has " + std::to_string(rank) +
                     " dimensions (dim[0]), but brickray reads 3-D and 4-D volumes");
  for (int a = 1; a <= rank; ++a)
    if (h.dim[a] < 1)
      refuse(path, "dim[" + std::to_string(a) + "] is " + std::to_string(h.dim[a]) +
                       ", but every dimension must be at least 1");
  VolumeInfo info;
  info.dims = {h.dim[1], h.dim[2], h.dim[3]};
  info.timeSteps = rank == 4 ? h.dim[4] : 1;
  auto type = niftiType(h.datatype);
  if (!type)
    refuse(path, "its datatype " + std::to_string(h.datatype) + " (" + niftiTypeName(h.datatype) +
                     ") is not one brickray reads (uint8, int8, uint16, int16, uint32, int32, "
                     "float32, float64)");
  info.type = *type;
  if (h.bitpix != int(8 * scalarSize(*type)))
    refuse(path, "its bitpix is " + std::to_string(h.bitpix) + ", but datatype " +
                     scalarName(*type) + " has " + std::to_string(8 * scalarSize(*type)) + " bits");
  for (int a = 0; a < 3; ++a) {
    // Zero or missing pixdim means "not recorded": unit spacing, as most tools assume.
    const double d = std::fabs(double(h.pixdim[a + 1]));
    info.spacing[a] = std::isfinite(d) && d > 0 ? d : 1.0;
  }
  info.origin = niftiOrigin(h);
  info.centering = Centering::Nodal;
  info.variables = {info.variable};
  if (std::isfinite(h.scl_slope) && h.scl_slope != 0) {
    info.valueScale = h.scl_slope;
    info.valueOffset = std::isfinite(h.scl_inter) ? h.scl_inter : 0.0;
  }
  return info;
}

// Where the values start: (int)vox_offset, as the NIfTI-1 standard says.
int64_t voxOffset(const std::string& path, const nifti_1_header& h) {
  if (!std::isfinite(h.vox_offset) || h.vox_offset < 348)
    refuse(path, "its vox_offset " + numberText(h.vox_offset) + " lies inside the 348-byte header");
  // Refused before the conversion, which is undefined for values past INT64_MAX; 2^62 also
  // leaves room to add the data's byte count without overflow checks wrapping.
  if (h.vox_offset >= 0x1p62f)
    refuse(path,
           "its vox_offset " + numberText(h.vox_offset) + " is too large for a 64-bit byte offset");
  return int64_t(h.vox_offset);
}

// Checks that the file holds every time step's values; returns the bytes of one step.
int64_t checkDataSize(const std::string& path, const NiftiFile& f, const VolumeInfo& info,
                      int64_t offset) {
  const auto stepBytes = checkedBytes(info.dims, int64_t(scalarSize(info.type)));
  const auto allBytes = stepBytes ? checkedMul(*stepBytes, info.timeSteps) : std::nullopt;
  if (!allBytes || *allBytes > INT64_MAX - offset)
    refuse(path, "its dimensions are too large for a 64-bit byte count");
  // A gzip stream's length is only known once decompressed: a short one fails when read.
  if (!f.gzip && f.plainSize < offset + *allBytes)
    refuse(path, "it has " + std::to_string(f.plainSize) + " bytes, but vox_offset " +
                     std::to_string(offset) + " plus " + dimsText(info.dims) + "x" +
                     std::to_string(info.timeSteps) + " " + scalarName(info.type) +
                     " values need " + std::to_string(offset + *allBytes));
  return *stepBytes;
}

// Time of each step, step * pixdim[4] in seconds, when the header records a step.
std::vector<double> niftiTimes(const nifti_1_header& h, int steps) {
  std::vector<double> time;
  if (h.dim[0] == 4 && std::isfinite(h.pixdim[4]) && h.pixdim[4] > 0)
    for (int t = 0; t < steps; ++t)
      time.push_back(t * double(h.pixdim[4]) * secondsPerTimeUnit(h.xyzt_units));
  return time;
}

}  // namespace

std::unique_ptr<VolumeSource> openNifti(const std::string& path, const OpenOptions& options) {
  NiftiFile f = openNiftiFile(path);
  bool swap = false;
  const nifti_1_header h = readNiftiHeader(path, f, swap);
  VolumeInfo info = describeNifti(path, h);
  const int64_t offset = voxOffset(path, h);
  const int64_t stepBytes = checkDataSize(path, f, info, offset);
  checkOptions(info, options, path);  // the time step decides where the values are
  info.timeStep = options.timeStep;
  const ArrayLayout layout{offset + int64_t(info.timeStep) * stepBytes, info.dims,
                           scalarSize(info.type), swap};
  return std::make_unique<NiftiSource>(std::move(f.file), f.gzip, info, layout,
                                       niftiTimes(h, info.timeSteps));
}

}  // namespace br
