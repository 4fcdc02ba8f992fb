// Parallel reads of an x-fastest array in one file with MPI-IO: each rank's boxes become
// subarray file views, read collectively (MPI_File_read_all, two-phase I/O) or independently
// (MPI_File_read) as IoContext::mode says. Raw and BOV files read through here under MPI.
#pragma once
#include <string>
#include <vector>

#include "read/ByteFile.h"
#include "read/VolumeSource.h"

namespace br {

// True when io asks for a parallel read this build can do with MPI-IO (several MPI ranks).
bool canUseMpiIo(const IoContext& io);

// What one MPI-IO call reads (`file`, a box of the file) and where it lands: `target` (inside
// `file`, the same box unless the call sieves whole rows for a narrower box) goes to dst.
struct MpiPiece {
  Box3i file, target;
  char* dst = nullptr;
};

// The calls that read `reads` from an array of `dims` values of valueSize bytes: z-slabs of at
// most pieceBytes (sieveBytes where whole rows are read for a box narrower than the array but at
// least a quarter of its width), cut further into single slices and then runs of rows so that
// no call reads more than maxValues values (MPI counts are int: a slice of a 2^31-value brick
// may have more). Every target's values land in order, so the targets tile each box's buffer.
std::vector<MpiPiece> planMpiPieces(const std::vector<BoxRead>& reads, const Vec3i& dims,
                                    int64_t valueSize, int64_t pieceBytes, int64_t sieveBytes,
                                    int64_t maxValues);

// Collective over io.comm (every rank calls it, each with its own boxes): reads every box of
// `reads` from the array at `layout` in the file `path`, in native byte order. Large boxes are
// read in slabs of at most a few hundred MiB per call, so the collective buffers stay bounded
// and the progress counter moves. A failure on some ranks is held until every rank has made
// every collective call, then thrown as InputError on the ranks that failed (a failure to open
// the file is thrown on every rank). Requires canUseMpiIo(io).
void readBoxesMpiIo(const std::string& path, const ArrayLayout& layout,
                    const std::vector<BoxRead>& reads, const IoContext& io);

}  // namespace br
