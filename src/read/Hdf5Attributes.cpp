// The grid of an HDF5 dataset from its attributes (origin, spacing or element_size_um,
// centering, scale_factor, add_offset), as docs/formats.md describes.
#include <optional>
#include <vector>

#include "core/Error.h"
#include "read/Hdf5Common.h"
#include "read/Parse.h"

namespace br::hdf5 {

namespace {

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

}  // namespace

VolumeInfo gridFromAttributes(hid_t dset, const std::string& path, const std::string& dataset) {
  return gridFromAttributes(Attributes(dset, path, dataset));
}

}  // namespace br::hdf5
