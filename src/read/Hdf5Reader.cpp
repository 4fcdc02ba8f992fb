// HDF5 datasets, file.h5[:/group/dataset]: 3-D arrays in C order (z, y, x), so brickray's x is
// the last and fastest dimension, or 4-D (t, z, y, x) time series. A box is read with one
// H5Dread of a hyperslab (HDF5 touches only the chunks it needs and converts to native byte
// order); with several MPI ranks all boxes are read through parallel HDF5 over MPI-IO. The grid
// comes from the dataset's attributes (origin, spacing or element_size_um, centering,
// scale_factor, add_offset), as docs/formats.md describes.
#include <hdf5.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/Readers.h"

#if defined(BRICKRAY_HAVE_MPI) && defined(H5_HAVE_PARALLEL)
#include <mpi.h>
#define BRICKRAY_PARALLEL_HDF5 1
#endif

namespace br {

namespace {

constexpr const char* kTypeList = "uint8, int8, uint16, int16, uint32, int32, float32 or float64";

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Id& operator=(Id&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  ~Id() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// The message of the innermost entry of HDF5's error stack (where the error was detected), for
// the end of our own sentence; the stack is cleared.
std::string hdf5Detail() {
  std::string detail;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
        if (n == 0 && e->desc) *static_cast<std::string*>(data) = e->desc;
        return 0;
      },
      &detail);
  H5Eclear2(H5E_DEFAULT);
  detail = trim(printableText(detail));
  while (!detail.empty() && detail.back() == '.') detail.pop_back();
  return detail.empty() ? "HDF5 gives no reason" : "HDF5: " + detail;
}

// HDF5 prints its error stack to stderr by default; brickray reports one sentence instead.
void quietHdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

// File access without the lock failure on file systems that have no locks (read-only use).
Id fileAccess() {
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  return fapl;
}

// The native memory type for a dataset's stored type, or the reason brickray cannot read it.
struct ValueType {
  std::optional<ScalarType> type;
  hid_t native = -1;
  std::string name;  // what the file holds, for messages ("int64", "strings")
};

ValueType valueType(hid_t dtype) {
  const size_t size = H5Tget_size(dtype);
  const std::string bits = std::to_string(8 * size);
  switch (H5Tget_class(dtype)) {
    case H5T_INTEGER: {
      const bool sign = H5Tget_sign(dtype) == H5T_SGN_2;
      const std::string name = (sign ? "int" : "uint") + bits;
      switch (size) {
        case 1:
          return sign ? ValueType{ScalarType::Int8, H5T_NATIVE_INT8, name}
                      : ValueType{ScalarType::UInt8, H5T_NATIVE_UINT8, name};
        case 2:
          return sign ? ValueType{ScalarType::Int16, H5T_NATIVE_INT16, name}
                      : ValueType{ScalarType::UInt16, H5T_NATIVE_UINT16, name};
        case 4:
          return sign ? ValueType{ScalarType::Int32, H5T_NATIVE_INT32, name}
                      : ValueType{ScalarType::UInt32, H5T_NATIVE_UINT32, name};
        default:
          return {std::nullopt, -1, name};
      }
    }
    case H5T_FLOAT:
      if (size == 4) return {ScalarType::Float32, H5T_NATIVE_FLOAT, "float32"};
      if (size == 8) return {ScalarType::Float64, H5T_NATIVE_DOUBLE, "float64"};
      return {std::nullopt, -1, "float" + bits};
    case H5T_STRING:
      return {std::nullopt, -1, "strings"};
    case H5T_COMPOUND:
      return {std::nullopt, -1, "compound values (several fields each)"};
    case H5T_ARRAY:
      return {std::nullopt, -1, "array values (several components each)"};
    case H5T_ENUM:
      return {std::nullopt, -1, "enum values"};
    case H5T_VLEN:
      return {std::nullopt, -1, "variable-length sequences"};
    case H5T_BITFIELD:
      return {std::nullopt, -1, "bitfields"};
    case H5T_OPAQUE:
      return {std::nullopt, -1, "opaque bytes"};
    case H5T_REFERENCE:
      return {std::nullopt, -1, "references"};
    default:
      return {std::nullopt, -1, "values of an unknown type class"};
  }
}

std::string dimsList(const std::vector<hsize_t>& d) {
  std::string s;
  for (hsize_t n : d) {
    if (!s.empty()) s += 'x';
    s += std::to_string(n);
  }
  return s;
}

// What one dataset is, or why brickray cannot read it (`why` non-empty: a short reason for lists,
// and `hint`, what brickray would read instead, to follow it in the message about this dataset).
struct DatasetShape {
  std::string why, hint;
  std::vector<hsize_t> dims;  // as stored: (z, y, x) or (t, z, y, x)
  ValueType value;
  std::string layout;  // "" (contiguous), "chunked, shuffle+deflate", ...
};

DatasetShape describe(hid_t dset) {
  DatasetShape s;
  Id space(H5Dget_space(dset), H5Sclose);
  Id dtype(H5Dget_type(dset), H5Tclose);
  Id dcpl(H5Dget_create_plist(dset), H5Pclose);
  if (!space || !dtype || !dcpl) {
    s.why = "cannot be opened (" + hdf5Detail() + ")";
    return s;
  }
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (H5Sget_simple_extent_type(space.get()) != H5S_SIMPLE || rank < 1) {
    s.why = "holds a single value, not an array";
    return s;
  }
  s.dims.resize(size_t(rank));
  H5Sget_simple_extent_dims(space.get(), s.dims.data(), nullptr);
  s.value = valueType(dtype.get());
  if (rank != 3 && rank != 4) {
    s.why = "is " + std::to_string(rank) + "-D (" + dimsList(s.dims) + ")";
    s.hint = ", but brickray reads 3-D (z, y, x) and 4-D (t, z, y, x) datasets";
    return s;
  }
  // (z, y, x, c), as ilastik and many h5py scripts store channels, would read as a time series
  // of volumes 1 to 4 values wide: refused, since no real volume is that thin in x.
  if (rank == 4 && s.dims[3] <= 4) {
    s.why = "is 4-D (" + dimsList(s.dims) + ") with " + std::to_string(s.dims[3]) +
            " values last, which looks like components per voxel (z, y, x, c)";
    s.hint = ", but brickray reads one value per voxel, and a 4-D dataset as (t, z, y, x)";
    return s;
  }
  if (!s.value.type) {
    s.why = "holds " + s.value.name;
    s.hint = std::string(", but brickray reads ") + kTypeList;
    return s;
  }
  for (hsize_t n : s.dims)
    if (n < 1 || n > hsize_t(INT32_MAX)) {
      s.why = "has the dimensions " + dimsList(s.dims);
      s.hint = ", but each must be 1 to 2^31-1";
      return s;
    }
  if (H5Pget_layout(dcpl.get()) == H5D_CHUNKED) s.layout = "chunked";
  std::string filters;
  for (int i = 0, n = H5Pget_nfilters(dcpl.get()); i < n; ++i) {
    unsigned flags = 0, config = 0;
    size_t nvalues = 0;
    char name[64] = "";
    const H5Z_filter_t f = H5Pget_filter2(dcpl.get(), unsigned(i), &flags, &nvalues, nullptr,
                                          sizeof name, name, &config);
    const std::string label = name[0] ? printableText(name) : "filter " + std::to_string(f);
    if (H5Zfilter_avail(f) <= 0) {
      s.why = "is compressed with the filter '" + label + "' (" + std::to_string(f) +
              "), which this HDF5 library does not have";
      s.hint = "; rewrite it with gzip (deflate)";
      return s;
    }
    if (!filters.empty()) filters += '+';
    filters += label;
  }
  if (!filters.empty()) s.layout += s.layout.empty() ? filters : ", " + filters;
  return s;
}

// Every dataset reachable through hard links, in name order, with the reason it is unsuitable.
struct Listed {
  std::string path, why;
};

std::vector<Listed> listDatasets(hid_t file) {
  std::vector<Listed> all;
  H5Lvisit(
      file, H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t group, const char* name, const H5L_info_t* link, void* data) -> herr_t {
        if (link->type != H5L_TYPE_HARD) return 0;
        Id obj(H5Oopen(group, name, H5P_DEFAULT), H5Oclose);
        if (obj && H5Iget_type(obj.get()) == H5I_DATASET)
          static_cast<std::vector<Listed>*>(data)->push_back(
              {"/" + std::string(name), describe(obj.get()).why});
        return 0;
      },
      &all);
  H5Eclear2(H5E_DEFAULT);
  std::sort(all.begin(), all.end(),
            [](const Listed& a, const Listed& b) { return a.path < b.path; });
  return all;
}

// "a, b, c" of at most 8 names, then how many more.
std::string nameList(const std::vector<std::string>& names, const char* separator = ", ") {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 8; ++i) {
    if (i) s += separator;
    s += printableText(names[i]);
  }
  if (names.size() > 8) s += " and " + std::to_string(names.size() - 8) + " more";
  return s;
}

// file.h5:/group/name -> {file.h5, /group/name}; a bare file keeps an empty dataset path. The
// split is at the last ".h5:" (or .hdf5:, .he5:, .hdf:), unless the whole input is a file.
std::pair<std::string, std::string> splitInput(const std::string& input) {
  struct stat st {};
  if (::stat(input.c_str(), &st) == 0) return {input, ""};
  const std::string up = upperCase(input);
  size_t cut = std::string::npos;
  for (std::string ext : {".H5:", ".HDF5:", ".HE5:", ".HDF:"}) {
    const size_t at = up.rfind(ext);
    if (at != std::string::npos && (cut == std::string::npos || at + ext.size() > cut))
      cut = at + ext.size();
  }
  if (cut == std::string::npos) return {input, ""};
  return {input.substr(0, cut - 1), input.substr(cut)};
}

// "/group/name" for "group/name" and "/group/name/" (HDF5 paths from the file's root).
std::string absolute(std::string dataset) {
  while (dataset.size() > 1 && dataset.back() == '/') dataset.pop_back();
  return dataset.empty() || dataset[0] == '/' ? dataset : "/" + dataset;
}

class Hdf5Source final : public VolumeSource {
 public:
  Hdf5Source(std::string path, std::string dataset, Id file, Id dset, const VolumeInfo& info,
             hid_t native, int rank, std::string layout)
      : path_(std::move(path)),
        dataset_(std::move(dataset)),
        file_(std::move(file)),
        dset_(std::move(dset)),
        info_(info),
        native_(native),
        rank_(rank),
        layout_(std::move(layout)) {}
  ~Hdf5Source() override {
    dset_.reset();  // before the file, so that the file really closes
    file_.reset();
  }
  const VolumeInfo& info() const override { return info_; }
  std::string formatName() const override {
    return layout_.empty() ? "hdf5" : "hdf5 (" + layout_ + ")";
  }

  void read(const Box3i& box, void* dst) override {
    checkBoxInside(box, info_.dims, path_);
    if (box.empty()) return;
    quietHdf5();
    if (!dset_) reopen();
    Id fspace(H5Dget_space(dset_.get()), H5Sclose);
    const hsize_t count = hsize_t(box.count());
    Id mspace(H5Screate_simple(1, &count, nullptr), H5Sclose);
    if (!fspace || !mspace || !select(fspace.get(), box) ||
        H5Dread(dset_.get(), native_, mspace.get(), fspace.get(), H5P_DEFAULT, dst) < 0)
      throw InputError(readFailure(box));
  }

  void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io) override {
#ifdef BRICKRAY_PARALLEL_HDF5
    if (io.comm && io.comm->size() > 1 && io.comm->mpiComm()) {
      readParallel(reads, io);
      return;
    }
#endif
    VolumeSource::readBoxes(reads, io);
  }

 private:
  // The box (and the time step) as a hyperslab of the file's (t,) z, y, x dimensions.
  bool select(hid_t fspace, const Box3i& box) const {
    hsize_t start[4], count[4];
    const int t = rank_ == 4 ? 1 : 0;
    if (t) start[0] = hsize_t(info_.timeStep), count[0] = 1;
    for (int a = 0; a < 3; ++a) {
      start[t + 2 - a] = hsize_t(box.lo[a]);
      count[t + 2 - a] = hsize_t(box.hi[a] - box.lo[a]);
    }
    return H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, nullptr, count, nullptr) >= 0;
  }
  std::string readFailure(const Box3i& box) const {
    auto text = [](const Vec3i& v) {
      return std::to_string(v.x) + "," + std::to_string(v.y) + "," + std::to_string(v.z);
    };
    return "The HDF5 file '" + printableText(path_) + "' cannot be read: dataset '" +
           printableText(dataset_) + "' fails for the values from " + text(box.lo) + " to " +
           text(box.hi) + " (" + hdf5Detail() + ").";
  }
  // After a parallel read closed the serial handles.
  void reopen() {
    Id fapl = fileAccess();
    file_ = Id(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
    if (file_) dset_ = Id(H5Dopen2(file_.get(), dataset_.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dset_)
      throw InputError("The HDF5 file '" + printableText(path_) + "' cannot be opened again (" +
                       hdf5Detail() + ").");
  }

#ifdef BRICKRAY_PARALLEL_HDF5
  // Collective over io.comm: every rank opens the file with MPI-IO, then takes part in R rounds
  // of H5Dread (R = the most boxes any rank has), selecting nothing where it has no box r, and
  // closes the file. A rank that fails carries on through every collective call and throws only
  // at the end, so that no rank waits forever. Each dst is written only during its own round.
  void readParallel(const std::vector<BoxRead>& reads, const IoContext& io) {
    quietHdf5();
    const MPI_Comm comm = *static_cast<const MPI_Comm*>(io.comm->mpiComm());
    const int64_t valueSize = int64_t(scalarSize(info_.type));
    // Large boxes go in z-slabs of at most kSlabBytes, which bounds MPI-IO's collective buffers
    // and moves the progress counter.
    constexpr int64_t kSlabBytes = int64_t(256) << 20;
    std::vector<BoxRead> inside;
    bool outside = false;  // a caller's bug, thrown as InternalError once the collectives end
    for (const BoxRead& r : reads) {
      if (r.box.empty() || Box3i{{0, 0, 0}, info_.dims}.contains(r.box))
        inside.push_back(r);
      else
        outside = true;
    }
    const std::vector<BoxRead> pieces = cutIntoSlabs(inside, valueSize, kSlabBytes);
    // The serial handles close first, so that the file is open through one driver only.
    dset_.reset();
    file_.reset();
    std::string error;  // this rank's first failure
    auto note = [&](const std::string& what) {
      if (error.empty()) error = what;
    };
    {
      Id fapl = fileAccess();
      H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL);
      Id file(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
      Id dset = file ? Id(H5Dopen2(file.get(), dataset_.c_str(), H5P_DEFAULT), H5Dclose) : Id();
      Id fspace = dset ? Id(H5Dget_space(dset.get()), H5Sclose) : Id();
      if (!fspace)
        note("The HDF5 file '" + printableText(path_) + "' cannot be opened with MPI-IO (" +
             hdf5Detail() + ").");
      // The rounds are collective H5Dread calls: only ranks that all opened the file may enter.
      double status[2] = {error.empty() ? 0.0 : 1.0, double(pieces.size())};
      io.comm->allreduceMax(status, 2);
      Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
      H5Pset_dxpl_mpio(
          dxpl.get(), io.mode == IoMode::Collective ? H5FD_MPIO_COLLECTIVE : H5FD_MPIO_INDEPENDENT);
      const int64_t rounds = status[0] == 0 ? int64_t(status[1]) : 0;
      // What ran: HDF5 may break a collective request into independent I/O (it reports which).
      IoMethod used = ioMethodOf(io.mode);
      for (int64_t r = 0; r < rounds; ++r) {
        const bool mine = r < int64_t(pieces.size());
        const hsize_t count = mine ? hsize_t(pieces[r].box.count()) : 1;
        Id mspace(H5Screate_simple(1, &count, nullptr), H5Sclose);
        bool ok = mine ? select(fspace.get(), pieces[r].box)
                       : H5Sselect_none(fspace.get()) >= 0 && H5Sselect_none(mspace.get()) >= 0;
        char unused = 0;
        void* dst = mine ? pieces[r].dst : &unused;
        ok = H5Dread(dset.get(), native_, mspace.get(), fspace.get(), dxpl.get(), dst) >= 0 && ok;
        H5D_mpio_actual_io_mode_t actual = H5D_MPIO_NO_COLLECTIVE;
        if (ok && H5Pget_mpio_actual_io_mode(dxpl.get(), &actual) >= 0 &&
            actual == H5D_MPIO_NO_COLLECTIVE)
          used = IoMethod::Independent;
        if (!ok && mine) note(readFailure(pieces[r].box));
        if (!ok && !mine)
          note("The HDF5 file '" + printableText(path_) +
               "' cannot be read: a collective read of '" + printableText(dataset_) + "' fails (" +
               hdf5Detail() + ").");
        if (mine) io.addProgress(pieces[r].box.count() * valueSize);
      }
      io.record(used);
    }  // dxpl, fspace, dset, then the file close (collective) on every rank that opened it
    if (outside)
      throw InternalError("readBoxes was given a box outside the volume of " + path_ + ".");
    if (!error.empty()) throw InputError(error);
  }
#endif

  std::string path_, dataset_;
  Id file_, dset_;  // serial handles: open from openHdf5 until a parallel read
  VolumeInfo info_;
  hid_t native_;  // H5T_NATIVE_* of the stored type: HDF5 converts the byte order
  int rank_;      // 3 or 4 (time first)
  std::string layout_;
};

// Reads a dataset's metadata attributes; every failure names the file, the dataset and the
// attribute.
class Attributes {
 public:
  Attributes(hid_t dset, std::string path, std::string dataset)
      : dset_(dset), path_(std::move(path)), dataset_(std::move(dataset)) {}

  [[noreturn]] void fail(const std::string& name, const std::string& why) const {
    throw InputError("The HDF5 file '" + printableText(path_) +
                     "' cannot be used: the attribute '" + name + "' of dataset '" +
                     printableText(dataset_) + "' " + why + ".");
  }
  // All values of a numeric attribute, or nullopt when there is none.
  std::optional<std::vector<double>> numbers(const char* name) const {
    Id attr = open(name);
    if (!attr) return std::nullopt;
    Id type(H5Aget_type(attr.get()), H5Tclose);
    const H5T_class_t c = H5Tget_class(type.get());
    if (c != H5T_INTEGER && c != H5T_FLOAT) fail(name, "is not numeric");
    std::vector<double> v(size_t(points(attr.get(), name)));
    if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
      fail(name, "cannot be read (" + hdf5Detail() + ")");
    for (double d : v)
      if (!std::isfinite(d)) fail(name, "holds a value that is not finite");
    return v;
  }
  std::optional<Vec3> triple(const char* name, bool zyx, bool positive) const {
    auto v = numbers(name);
    if (!v) return std::nullopt;
    if (v->size() != 3)
      fail(name, "has " + std::to_string(v->size()) + " values, but must have 3 (" +
                     (zyx ? "z, y, x" : "x, y, z") + ")");
    Vec3 r{(*v)[0], (*v)[1], (*v)[2]};
    if (zyx) std::swap(r.x, r.z);
    if (positive && !(r.x > 0 && r.y > 0 && r.z > 0)) fail(name, "must be three positive numbers");
    return r;
  }
  std::optional<double> number(const char* name) const {
    auto v = numbers(name);
    if (!v) return std::nullopt;
    if (v->size() != 1)
      fail(name, "has " + std::to_string(v->size()) + " values, but must be one number");
    return (*v)[0];
  }
  // A string attribute (fixed or variable length), or nullopt when there is none.
  std::optional<std::string> text(const char* name) const {
    Id attr = open(name);
    if (!attr) return std::nullopt;
    Id type(H5Aget_type(attr.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING || points(attr.get(), name) != 1)
      fail(name, "must be one string");
    std::string s;
    if (H5Tis_variable_str(type.get()) > 0) {
      Id mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
      char* p = nullptr;
      if (H5Aread(attr.get(), mem.get(), &p) < 0)
        fail(name, "cannot be read (" + hdf5Detail() + ")");
      s = p ? p : "";
      H5free_memory(p);
    } else {
      s.assign(H5Tget_size(type.get()), '\0');
      if (H5Aread(attr.get(), type.get(), s.data()) < 0)
        fail(name, "cannot be read (" + hdf5Detail() + ")");
      s = s.substr(0, s.find('\0'));
    }
    return trim(s);
  }

 private:
  Id open(const char* name) const {
    if (H5Aexists(dset_, name) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return Id();
    }
    Id attr(H5Aopen(dset_, name, H5P_DEFAULT), H5Aclose);
    if (!attr) fail(name, "cannot be opened (" + hdf5Detail() + ")");
    return attr;
  }
  int64_t points(hid_t attr, const char* name) const {
    Id space(H5Aget_space(attr), H5Sclose);
    const hssize_t n = H5Sget_simple_extent_npoints(space.get());
    if (n < 1 || n > 64) fail(name, "has " + std::to_string(n) + " values");
    return n;
  }

  hid_t dset_;
  std::string path_, dataset_;
};

VolumeInfo gridFromAttributes(const Attributes& a) {
  VolumeInfo info;
  if (auto c = a.text("centering")) {
    const std::string u = upperCase(*c);
    if (u == "ZONAL" || u == "CELL")
      info.centering = Centering::Zonal;
    else if (u != "NODAL" && u != "POINT")
      a.fail("centering", "is '" + printableText(*c) + "', but must be 'nodal' or 'zonal'");
  }
  if (auto o = a.triple("origin", false, false)) info.origin = *o;
  if (auto s = a.triple("spacing", false, true))
    info.spacing = *s;
  else if (auto e = a.triple("element_size_um", true, true))
    info.spacing = *e;
  else if (auto e2 = a.triple("element_size", true, true))
    info.spacing = *e2;
  if (auto s = a.number("scale_factor")) {
    if (*s == 0) a.fail("scale_factor", "is 0, which would make every value the same");
    info.valueScale = *s;
  }
  if (auto o = a.number("add_offset")) info.valueOffset = *o;
  return info;
}

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw InputError("The HDF5 file '" + printableText(path) + "' cannot be used: " + why + ".");
}

// The file opened read-only, after telling a missing file, a non-HDF5 file and a damaged one
// apart.
Id openHdf5File(const std::string& path) {
  { PlainFile exists(path); }  // a clear message for a missing file or a folder
  const htri_t isHdf5 = H5Fis_hdf5(path.c_str());
  if (isHdf5 == 0) refuse(path, "it is not an HDF5 file (it has no HDF5 signature)");
  Id fapl = fileAccess();
  Id file(isHdf5 > 0 ? H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()) : -1, H5Fclose);
  if (!file)
    refuse(path, "HDF5 cannot open it (" + hdf5Detail() +
                     "), so it is damaged, cut short or written by a newer HDF5");
  return file;
}

// The datasets of a file, and those brickray can read (in name order).
struct Catalogue {
  std::vector<Listed> listed;
  std::vector<std::string> suitable;
  std::string available() const {
    return suitable.empty() ? std::string("it has no 3-D or 4-D numeric dataset")
                            : "its datasets brickray can read are " + nameList(suitable);
  }
};

// The dataset the input or --var names, else the first one brickray can read.
std::string chooseDataset(const std::string& path, const std::string& input,
                          const std::string& named, const std::string& var, const Catalogue& c) {
  if (!named.empty() && !var.empty() && named != var)
    throw UsageError("'" + printableText(input) + "' names the dataset '" + printableText(named) +
                     "' and --var names '" + printableText(var) + "': give the dataset once.");
  if (!named.empty() || !var.empty()) return !named.empty() ? named : var;
  if (c.suitable.empty()) {
    std::vector<std::string> why;
    for (const Listed& l : c.listed) why.push_back(l.path + " " + l.why);
    refuse(path, c.listed.empty()
                     ? "it holds no datasets"
                     : "it has no dataset brickray can read (" + nameList(why, "; ") + ")");
  }
  return c.suitable.front();  // info.variable says which
}

// Walks the dataset's path so that a missing group and a missing dataset are told apart.
void checkDatasetPath(hid_t file, const std::string& path, const std::string& dataset,
                      const Catalogue& c) {
  for (size_t at = 1; at <= dataset.size();) {
    size_t end = dataset.find('/', at);
    if (end == std::string::npos) end = dataset.size();
    const bool last = end == dataset.size();
    const std::string sofar = dataset.substr(0, end);
    at = end + 1;
    if (sofar.back() == '/' && !last) continue;  // "//" in a path
    if (H5Lexists(file, sofar.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      refuse(path, "it has no " + std::string(last ? "dataset" : "group") + " '" +
                       printableText(sofar) + "'; " + c.available());
    }
    Id obj(H5Oopen(file, sofar.c_str(), H5P_DEFAULT), H5Oclose);
    if (!obj)
      refuse(path, "'" + printableText(sofar) + "' cannot be opened (" + hdf5Detail() + ")");
    const H5I_type_t type = H5Iget_type(obj.get());
    if (!last && type != H5I_GROUP)
      refuse(path, "'" + printableText(sofar) + "' is a dataset, not a group; " + c.available());
    if (last && type != H5I_DATASET)
      refuse(path, "'" + printableText(sofar) + "' is " +
                       (type == H5I_GROUP ? "a group" : "a datatype") + ", not a dataset; " +
                       c.available());
  }
}

// The grid: the dataset's (t,) z, y, x shape and type, placed by its attributes.
VolumeInfo describeDataset(hid_t dset, const std::string& path, const std::string& dataset,
                           const DatasetShape& shape) {
  VolumeInfo info = gridFromAttributes(Attributes(dset, path, dataset));
  const int t = shape.dims.size() == 4 ? 1 : 0;
  info.dims = {int64_t(shape.dims[t + 2]), int64_t(shape.dims[t + 1]), int64_t(shape.dims[t])};
  info.type = *shape.value.type;
  info.timeSteps = t ? int(shape.dims[0]) : 1;
  info.variable = dataset;
  if (!checkedBytes(info.dims, int64_t(scalarSize(info.type))))
    refuse(path,
           "its dataset '" + printableText(dataset) + "' is too large for a 64-bit byte count");
  return info;
}

}  // namespace

std::unique_ptr<VolumeSource> openHdf5(const std::string& input, const OpenOptions& options) {
  quietHdf5();
  auto [path, named] = splitInput(input);
  Id file = openHdf5File(path);
  Catalogue c;
  c.listed = listDatasets(file.get());
  for (const Listed& l : c.listed)
    if (l.why.empty()) c.suitable.push_back(l.path);
  const std::string dataset =
      chooseDataset(path, input, absolute(named), absolute(options.variable), c);
  checkDatasetPath(file.get(), path, dataset, c);

  Id dset(H5Dopen2(file.get(), dataset.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dset)
    refuse(path,
           "its dataset '" + printableText(dataset) + "' cannot be opened (" + hdf5Detail() + ")");
  const DatasetShape shape = describe(dset.get());
  if (!shape.why.empty())
    refuse(path, "its dataset '" + printableText(dataset) + "' " + shape.why + shape.hint);
  VolumeInfo info = describeDataset(dset.get(), path, dataset, shape);
  info.variables = c.suitable;
  checkOptions(info, OpenOptions{"", options.timeStep}, input);
  info.timeStep = options.timeStep;
  return std::make_unique<Hdf5Source>(path, dataset, std::move(file), std::move(dset), info,
                                      shape.value.native, int(shape.dims.size()), shape.layout);
}

}  // namespace br
