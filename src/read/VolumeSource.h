// The read stage's interface: a volume source reports its metadata and reads any sub-box of
// values, so that each brick (and later each rank) reads only what it holds.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Communicator.h"
#include "core/Volume.h"

namespace br {

// How the ranks of a distributed job read their parts of one file (--io). Collective: MPI-IO
// two-phase reads (MPI_File_read_all, or the format library's collective transfer); independent:
// each rank reads its own boxes with no coordination.
enum class IoMode { Collective, Independent };

// How a read actually ran, which the stats report: the two --io modes where the reader read
// with MPI-IO or its library's parallel transfer, or PerRank where each rank read its own boxes
// with plain reads (one process, a build without MPI, or a reader that has no parallel path:
// gzip streams, NetCDF, NIfTI, VTK, BOV bricklets, builtin volumes).
enum class IoMethod { Collective, Independent, PerRank };
// "collective", "independent", "per-rank".
const char* ioMethodName(IoMethod m);
IoMethod ioMethodOf(IoMode m);

// The job a read belongs to: readBoxes() is collective over `comm` when it has several ranks.
struct IoContext {
  Communicator* comm = nullptr;  // null: one process
  IoMode mode = IoMode::Collective;
  // When set, readers add the bytes of values they have delivered as they go (at least once per
  // box, more often for large boxes), for the progress line on a terminal.
  std::atomic<int64_t>* progressBytes = nullptr;
  // When set, readBoxes() writes how it read (the same on every rank: the choice depends only on
  // the source and the communicator).
  IoMethod* used = nullptr;
  void addProgress(int64_t bytes) const {
    if (progressBytes) progressBytes->fetch_add(bytes, std::memory_order_relaxed);
  }
  void record(IoMethod m) const {
    if (used) *used = m;
  }
};

// One box of values to read and where it goes (box.count() * scalarSize bytes).
struct BoxRead {
  Box3i box;
  void* dst = nullptr;
};

struct OpenOptions {
  std::string variable;  // empty: the input's first (or only) variable
  int timeStep = 0;
  // The caller wants info() only, now (a step of a .visit list other than the one rendered):
  // a reader may then skip walking values that it would otherwise check at open (ascii VTK), and
  // read() checks them instead. info().variables may then list fewer variables.
  bool headerOnly = false;
};

class VolumeSource {
 public:
  virtual ~VolumeSource() = default;
  virtual const VolumeInfo& info() const = 0;
  // Reads the stored values of `box` (value indices, inside info().dims) in the input's own
  // scalar type, x fastest, into dst (box.count() * scalarSize(info().type) bytes).
  // Throws InputError when the data cannot be read. Safe to call from one thread at a time.
  virtual void read(const Box3i& box, void* dst) = 0;
  // Reads this rank's boxes, in parallel with the other ranks of io.comm. Collective: every rank
  // calls it once, each with its own (possibly empty) list. A failure on any rank is reported
  // only after every rank has finished the collective calls, so that no rank waits forever; the
  // ranks that failed throw InputError (callers reach one verdict with agree()). The default
  // reads each box with read() in z-slabs (so that progress moves), which needs no coordination
  // (IoMethod::PerRank). Every override records through io.record() how it read.
  virtual void readBoxes(const std::vector<BoxRead>& reads, const IoContext& io);

  // Short name of the format the values come from ("raw", "bov", "nifti-1 (gzip)", "builtin
  // marschner-lobb"), for `brickray info` and the stats file.
  virtual std::string formatName() const { return "unknown"; }
  // Time of each time step as the input records it (BOV TIME; NIfTI step * pixdim[4], in
  // seconds); empty when the input records none. VolumeInfo has no field for it.
  virtual std::vector<double> timeValues() const { return {}; }
  // One line each on what the reader did to the grid that a user should know (an axis turned
  // to point down, a non-uniform axis resampled), for stderr at render and for `brickray info`.
  virtual std::vector<std::string> notes() const { return {}; }
  // The units of world x, y, z as the input records them ("degrees_east", "m"); "" where it
  // records none.
  virtual std::array<std::string, 3> axisUnits() const { return {}; }
};

// Cuts each non-empty box of `reads` into z-slabs of at most maxBytes (at least one z-slice
// each), in order, each with where its values go: how readers bound one call's buffers (MPI-IO's
// collective buffers, HDF5's) and move the progress counter.
std::vector<BoxRead> cutIntoSlabs(const std::vector<BoxRead>& reads, int64_t valueSize,
                                  int64_t maxBytes);

// Opens a file or a builtin:NAME[:N|:NXxNYxNZ] volume, choosing the reader by name from the
// registry (builtin prefix, then file extension / header). Throws InputError / UsageError.
std::unique_ptr<VolumeSource> openVolume(const std::string& input, const OpenOptions& options = {});

}  // namespace br
