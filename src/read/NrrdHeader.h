// The header of a NRRD file, parsed as teem 1.12 reads it (NrrdHeader.cpp), and the grid it
// describes (NrrdGrid.cpp), for the NRRD reader (NrrdReader.cpp), which finds the values.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "core/Volume.h"

namespace br {

// The fields of a NRRD header by teem's names (aliases resolved), with the file names of a
// "data file: LIST" and where attached data start. Every refusal names the file.
class NrrdHeader {
 public:
  // Reads the header up to its empty line (or, detached, to the end of the file); throws
  // InputError for a bad magic, an unknown or repeated field, binary bytes or an endless header.
  explicit NrrdHeader(const std::string& path);

  [[noreturn]] void fail(const std::string& why) const;
  const std::string& path() const { return path_; }
  int64_t dataStart() const { return dataStart_; }
  const std::vector<std::string>& list() const { return list_; }
  const std::string* find(const std::string& field) const;
  const std::string& require(const std::string& field) const;
  // The words of a per-axis field (lower case), exactly `dim` of them; `fallback` when absent.
  std::vector<std::string> words(const std::string& field, int dim,
                                 const std::string& fallback) const;
  // A per-axis field of numbers, NaN where it says nan or is absent.
  std::vector<double> numbers(const std::string& field, int dim) const;

 private:
  std::string path_;
  std::map<std::string, std::string> fields_;
  std::vector<std::string> list_;
  int64_t dataStart_ = -1;  // offset after the empty line ending the header; -1: none
};

// The value type the header names; refuses 64-bit integers and block with the reason.
ScalarType nrrdType(const NrrdHeader& h);
// The size of every file axis, after checking that there are 3 or 4 of them.
std::vector<int64_t> nrrdSizes(const NrrdHeader& h);
// Fills info's dims, spacing, origin, centering and time steps from the axes of `size`
// (kinds, centers, spacings, axis mins/maxs, space directions and origin), refusing what a
// brickray grid cannot show; returns the time of each step when the header gives it.
std::vector<double> placeNrrdGrid(const NrrdHeader& h, const std::vector<int64_t>& size,
                                  VolumeInfo& info);

}  // namespace br
