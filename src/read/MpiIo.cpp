#include "read/MpiIo.h"

#include <algorithm>
#include <climits>
#include <cstdint>
#include <cstring>

#include "core/Error.h"

#ifdef BRICKRAY_HAVE_MPI
#include <mpi.h>
#endif

namespace br {

namespace {

// Cuts a piece whose file box has more than maxValues values into single z-slices and those
// into runs of whole rows (rows are at most INT_MAX values: the axes are checked).
void cutToCount(const MpiPiece& p, int64_t valueSize, int64_t maxValues,
                std::vector<MpiPiece>& out) {
  if (p.file.count() <= maxValues) return out.push_back(p);
  const int64_t rowValues = p.file.size().x;
  const int64_t rows = std::max<int64_t>(1, maxValues / rowValues);
  char* dst = p.dst;
  for (int64_t z = p.file.lo.z; z < p.file.hi.z; ++z)
    for (int64_t y = p.file.lo.y; y < p.file.hi.y; y += rows) {
      MpiPiece q = p;
      q.file.lo.z = q.target.lo.z = z, q.file.hi.z = q.target.hi.z = z + 1;
      q.file.lo.y = q.target.lo.y = y;
      q.file.hi.y = q.target.hi.y = std::min(p.file.hi.y, y + rows);
      q.dst = dst;
      dst += q.target.count() * valueSize;
      out.push_back(q);
    }
}

}  // namespace

std::vector<MpiPiece> planMpiPieces(const std::vector<BoxRead>& reads, const Vec3i& dims,
                                    int64_t valueSize, int64_t pieceBytes, int64_t sieveBytes,
                                    int64_t maxValues) {
  const int64_t vs = valueSize, nx = dims.x;
  // Bricks whose rows are short but fill at least a quarter of the file's rows (a volume cut
  // across x) are read as whole rows through a bounce buffer and cut here, as readBox sieves:
  // each rank's view is then one contiguous run per slice instead of a piece per row.
  std::vector<MpiPiece> pieces;
  for (const BoxRead& r : reads) {
    const Vec3i s = r.box.size();
    const bool sieve = !r.box.empty() && s.x < nx && s.x * 4 >= nx;
    if (!sieve) {
      for (const BoxRead& slab : cutIntoSlabs({r}, vs, pieceBytes))
        cutToCount({slab.box, slab.box, static_cast<char*>(slab.dst)}, vs, maxValues, pieces);
      continue;
    }
    Box3i rows = r.box;
    rows.lo.x = 0, rows.hi.x = nx;
    auto* out = static_cast<char*>(r.dst);
    for (const BoxRead& slab : cutIntoSlabs({{rows, nullptr}}, vs, sieveBytes)) {
      Box3i target = slab.box;
      target.lo.x = r.box.lo.x, target.hi.x = r.box.hi.x;
      cutToCount({slab.box, target, out}, vs, maxValues, pieces);
      out += target.count() * vs;
    }
  }
  return pieces;
}

#ifdef BRICKRAY_HAVE_MPI
namespace {

// One call's worth of a box: whole z-slabs of it, at most kPieceBytes, cut to at most INT_MAX
// values (the count MPI takes).
constexpr int64_t kPieceBytes = int64_t(256) << 20;
// Whole rows read for a sieved brick per call (the bounce buffer's size, at least one slice).
constexpr int64_t kSieveBytes = int64_t(32) << 20;

}  // namespace

bool canUseMpiIo(const IoContext& io) {
  return io.comm && io.comm->size() > 1 && io.comm->mpiComm();
}

namespace {

std::string mpiMessage(int code) {
  char text[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, text, &length);
  std::string m(text, size_t(std::max(0, length)));
  while (!m.empty() && (m.back() == '.' || m.back() == '\n' || m.back() == ' ')) m.pop_back();
  return m;
}

// Opens path on every rank of comm with the hints of io.mode (two-phase collective buffering on
// for collective reads, data sieving for independent ones). Opening is collective but may fail
// on some ranks only: they agree, so none reads alone, and all throw the same error.
MPI_File openCollectively(MPI_Comm comm, const std::string& path, const IoContext& io,
                          MPI_Info& info) {
  MPI_Info_create(&info);
  MPI_Info_set(info, "romio_cb_read", io.mode == IoMode::Collective ? "enable" : "disable");
  MPI_File fh = MPI_FILE_NULL;
  const int rc = MPI_File_open(comm, path.c_str(), MPI_MODE_RDONLY, info, &fh);
  std::string error;
  if (rc != MPI_SUCCESS)
    error = "'" + path + "' cannot be opened for MPI-IO: " + mpiMessage(rc) + ".";
  const Verdict opened =
      io.comm->firstFailure(error.empty() ? Verdict{} : Verdict{Verdict::Kind::Input, error});
  if (opened.failed()) {
    if (fh != MPI_FILE_NULL) MPI_File_close(&fh);
    MPI_Info_free(&info);
    throw InputError(opened.message);
  }
  return fh;
}

// Puts one call's values where they belong: the target's rows out of the whole rows read into
// `bounce` (a sieved piece; null otherwise, the values are in place), in native byte order.
void deliver(const MpiPiece& p, const char* bounce, const ArrayLayout& layout) {
  const int64_t vs = int64_t(layout.valueSize);
  if (bounce) {
    const int64_t sx = p.target.size().x, rows = p.target.count() / sx;
    for (int64_t row = 0; row < rows; ++row)
      std::memcpy(p.dst + row * sx * vs, bounce + (row * layout.dims.x + p.target.lo.x) * vs,
                  size_t(sx * vs));
  }
  if (layout.swapBytes) swapBytes(p.dst, p.target.count(), layout.valueSize);
}

}  // namespace

void readBoxesMpiIo(const std::string& path, const ArrayLayout& layout,
                    const std::vector<BoxRead>& reads, const IoContext& io) {
  BR_CHECK(canUseMpiIo(io));
  io.record(ioMethodOf(io.mode));
  const MPI_Comm comm = *static_cast<const MPI_Comm*>(io.comm->mpiComm());
  for (const BoxRead& r : reads) checkBoxInside(r.box, layout.dims, path);
  if (layout.dims.x > INT_MAX || layout.dims.y > INT_MAX || layout.dims.z > INT_MAX)
    throw InputError("'" + path +
                     "' has more than 2^31 values along an axis, which MPI-IO "
                     "subarrays cannot describe; use --io independent.");
  const int64_t vs = int64_t(layout.valueSize);
  const std::vector<MpiPiece> pieces =
      planMpiPieces(reads, layout.dims, vs, kPieceBytes, kSieveBytes, INT_MAX);
  std::vector<char> bounce;
  MPI_Info info;
  const MPI_File fh = openCollectively(comm, path, io, info);
  std::string error;
  int rc = MPI_SUCCESS;

  MPI_Datatype value;
  MPI_Type_contiguous(int(layout.valueSize), MPI_BYTE, &value);
  MPI_Type_commit(&value);
  const int sizes[3] = {int(layout.dims.z), int(layout.dims.y), int(layout.dims.x)};

  // Every rank makes the same number of calls; a rank out of pieces reads nothing.
  double rounds = double(pieces.size());
  io.comm->allreduceMax(&rounds, 1);
  for (size_t i = 0; i < size_t(rounds); ++i) {
    const MpiPiece* p = i < pieces.size() ? &pieces[i] : nullptr;
    const bool sieved = p && !(p->file == p->target);
    if (sieved) bounce.resize(size_t(p->file.count() * vs));
    MPI_Datatype view = value;
    int count = 0;
    if (p) {
      const Vec3i s = p->file.size();
      const int sub[3] = {int(s.z), int(s.y), int(s.x)};
      const int start[3] = {int(p->file.lo.z), int(p->file.lo.y), int(p->file.lo.x)};
      MPI_Type_create_subarray(3, sizes, sub, start, MPI_ORDER_C, value, &view);
      MPI_Type_commit(&view);
      count = int(p->file.count());
    }
    // set_view is collective: the ranks that failed earlier keep calling it.
    rc = MPI_File_set_view(fh, MPI_Offset(layout.offset), value, view, "native", info);
    MPI_Status status;
    if (rc == MPI_SUCCESS) {
      void* dst = !p ? nullptr : sieved ? static_cast<void*>(bounce.data()) : p->dst;
      rc = io.mode == IoMode::Collective ? MPI_File_read_all(fh, dst, count, value, &status)
                                         : MPI_File_read(fh, dst, count, value, &status);
    } else if (io.mode == IoMode::Collective) {
      MPI_File_read_all(fh, nullptr, 0, value, &status);  // keep the collective in step
    }
    if (p) MPI_Type_free(&view);
    if (!error.empty() || !p) continue;
    int got = 0;
    if (rc == MPI_SUCCESS) MPI_Get_count(&status, value, &got);
    if (rc != MPI_SUCCESS)
      error = "Reading '" + path + "' with MPI-IO failed: " + mpiMessage(rc) + ".";
    else if (got != count)
      error = "'" + path + "' ended early: MPI-IO read " + std::to_string(got) + " of " +
              std::to_string(count) + " values of a brick.";
    if (!error.empty()) continue;
    deliver(*p, sieved ? bounce.data() : nullptr, layout);
    io.addProgress(p->target.count() * vs);
  }
  MPI_Type_free(&value);
  MPI_File close = fh;
  MPI_File_close(&close);
  MPI_Info_free(&info);
  if (!error.empty()) throw InputError(error);
}

#else

bool canUseMpiIo(const IoContext&) {
  return false;
}

void readBoxesMpiIo(const std::string& path, const ArrayLayout&, const std::vector<BoxRead>&,
                    const IoContext&) {
  throw InternalError("MPI-IO read of '" + path + "' in a build without MPI");
}

#endif

}  // namespace br
