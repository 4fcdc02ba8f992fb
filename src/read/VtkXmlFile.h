// The layout of a VTK XML image file (.vti), as VTK's vtkXMLDataParser reads it: the XML header
// parsed with expat up to <AppendedData> (whose raw bytes are not XML), and each data array
// opened where it lies (ascii, inline base64, appended raw or base64, zlib blocks). The image
// itself (pieces, extents, the world) is put together in VtkXmlReader.cpp.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/Error.h"
#include "read/ByteFile.h"
#include "read/Parse.h"
#include "read/VtkArrays.h"

struct XML_ParserStruct;  // expat's parser, kept out of this header

namespace br {

using Attributes = std::map<std::string, std::string>;

// The scalar type of a VTK XML type name (Int8 ... Float64); nullopt for the others.
std::optional<ScalarType> xmlType(const std::string& name);
// The attribute `key` of an element, or `fallback` when it has none.
std::string attribute(const Attributes& a, const std::string& key, const std::string& fallback);

// Throws the one-sentence refusal of the file.
struct Refusal {
  std::string path;
  [[noreturn]] void operator()(const std::string& why) const {
    throw InputError(
        printableText("The VTK image file '" + path + "' cannot be used: " + why + "."));
  }
};

// ---- The XML header, as far as <AppendedData> ----

struct XmlArray {
  Attributes attrs;
  bool cell = false;
  int64_t contentStart = 0;  // the byte after the start tag, where inline data begin
  int64_t words = 0;         // white-space separated runs of inline text
  int64_t chars = 0;         // non-space bytes of inline text
  bool inWord = false;
};

struct XmlPiece {
  Attributes attrs;
  std::string scalars[2];  // the Scalars attribute of PointData, CellData
  std::vector<XmlArray> arrays;
};

struct XmlHeader {
  std::string root;
  Attributes file, image;
  bool hasImage = false;
  std::vector<XmlPiece> pieces;
  std::optional<std::string> appendedEncoding;
  int64_t appendedTagEnd = -1;         // the byte after <AppendedData ...>
  std::vector<std::string> open;       // the open elements, root first
  std::optional<XmlArray> time;        // the ImageData's FieldData array TimeValue (ParaView's)
  XmlArray* counting = nullptr;        // the DataArray whose own text is being counted
  std::string error;                   // set by a handler, which must not throw through expat
  XML_ParserStruct* parser = nullptr;  // expat's XML_Parser while parsing
};

// Feeds expat the file up to the end of the <AppendedData ...> tag, as VTK's parser does.
XmlHeader parseHeader(PlainFile& file, const Refusal& fail);

// How the file stores its arrays (its VTKFile attributes and where AppendedData starts).
struct Encoding {
  std::shared_ptr<PlainFile> file;
  bool swap = false;       // values and headers in the other byte order than this machine's
  int64_t headerSize = 4;  // UInt32 or UInt64
  std::string compressor;  // "" or vtkZLibDataCompressor (others are refused on use)
  std::optional<std::string> appendedEncoding;
  int64_t appendedStart = 0;  // the byte after AppendedData's '_'
};

// Opens array `a` of `dims` values of `type`; `what` names it in messages. Every size in its
// header is checked against the file now.
std::unique_ptr<ValueArray> openArray(const Encoding& e, const XmlArray& a, const Vec3i& dims,
                                      ScalarType type, const std::string& what,
                                      const Refusal& fail);

}  // namespace br
