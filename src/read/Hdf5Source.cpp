// The HDF5 source: a box is one H5Dread of a hyperslab (HDF5 touches only the chunks it needs
// and converts to native byte order); with several MPI ranks every rank's boxes are read
// through parallel HDF5 over MPI-IO, in rounds of collective or independent H5Dreads.
#include <algorithm>
#include <vector>

#include "core/Error.h"
#include "read/Hdf5Common.h"
#include "read/ByteFile.h"
#include "read/Parse.h"

#ifdef BRICKRAY_PARALLEL_HDF5
#include <mpi.h>
#endif

namespace br::hdf5 {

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

void quietHdf5() {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

Id fileAccess() {
  Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
  H5Pset_file_locking(fapl.get(), true, true);
#endif
  return fapl;
}

namespace {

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

}  // namespace

std::unique_ptr<VolumeSource> makeHdf5Source(std::string path, std::string dataset, Id file,
                                             Id dset, const VolumeInfo& info, hid_t native,
                                             int rank, std::string layout) {
  return std::make_unique<Hdf5Source>(std::move(path), std::move(dataset), std::move(file),
                                      std::move(dset), info, native, rank, std::move(layout));
}

}  // namespace br::hdf5
