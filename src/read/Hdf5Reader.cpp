// HDF5 datasets, file.h5[:/group/dataset]: 3-D arrays in C order (z, y, x), so brickray's x is
// the last and fastest dimension, or 4-D (t, z, y, x) time series. This file finds and checks
// the dataset; Hdf5Attributes.cpp places its grid and Hdf5Source.cpp reads its boxes.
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
#include "read/Hdf5Common.h"
#include "read/Parse.h"
#include "read/Readers.h"

namespace br {

namespace {

using namespace hdf5;

constexpr const char* kTypeList = "uint8, int8, uint16, int16, uint32, int32, float32 or float64";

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
              {std::string("/") + name, describe(obj.get()).why});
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
      refuse(path, printableText("'" + sofar + "'") + " cannot be opened (" + hdf5Detail() + ")");
    const H5I_type_t type = H5Iget_type(obj.get());
    const std::string what = printableText("'" + sofar + "' is ");
    if (!last && type != H5I_GROUP) refuse(path, what + "a dataset, not a group; " + c.available());
    if (last && type != H5I_DATASET)
      refuse(path, what + (type == H5I_GROUP ? "a group" : "a datatype") + ", not a dataset; " +
                       c.available());
  }
}

// The grid: the dataset's (t,) z, y, x shape and type, placed by its attributes.
VolumeInfo describeDataset(hid_t dset, const std::string& path, const std::string& dataset,
                           const DatasetShape& shape) {
  VolumeInfo info = gridFromAttributes(dset, path, dataset);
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
  return makeHdf5Source(path, dataset, std::move(file), std::move(dset), info, shape.value.native,
                        int(shape.dims.size()), shape.layout);
}

}  // namespace br
