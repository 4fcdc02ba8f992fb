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

// Collective over io.comm (every rank calls it, each with its own boxes): reads every box of
// `reads` from the array at `layout` in the file `path`, in native byte order. Large boxes are
// read in slabs of at most a few hundred MiB per call, so the collective buffers stay bounded
// and the progress counter moves. A failure on some ranks is held until every rank has made
// every collective call, then thrown as InputError on the ranks that failed (a failure to open
// the file is thrown on every rank). Requires canUseMpiIo(io).
void readBoxesMpiIo(const std::string& path, const ArrayLayout& layout,
                    const std::vector<BoxRead>& reads, const IoContext& io);

}  // namespace br
