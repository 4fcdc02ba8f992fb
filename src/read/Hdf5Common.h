// What the HDF5 reader's files share (Hdf5Reader.cpp opens a dataset, Hdf5Attributes.cpp reads
// the grid from its attributes, Hdf5Source.cpp reads boxes): owned identifiers and HDF5's errors.
#pragma once
#include <hdf5.h>

#include <memory>
#include <string>
#include <utility>

#include "read/VolumeSource.h"

#if defined(BRICKRAY_HAVE_MPI) && defined(H5_HAVE_PARALLEL)
#define BRICKRAY_PARALLEL_HDF5 1
#endif

namespace br::hdf5 {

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
std::string hdf5Detail();
// HDF5 prints its error stack to stderr by default; brickray reports one sentence instead.
void quietHdf5();
// File access without the lock failure on file systems that have no locks (read-only use).
Id fileAccess();

// Origin, spacing, centering and value scaling from the dataset's attributes (the rest of info
// stays default); throws InputError naming the attribute that is wrong.
VolumeInfo gridFromAttributes(hid_t dset, const std::string& path, const std::string& dataset);

// The source over an open dataset of `rank` 3 or 4 (time first) dimensions, read as `native`.
std::unique_ptr<VolumeSource> makeHdf5Source(std::string path, std::string dataset, Id file,
                                             Id dset, const VolumeInfo& info, hid_t native,
                                             int rank, std::string layout);

}  // namespace br::hdf5
