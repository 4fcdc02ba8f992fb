// The one way brickray writes a file: into a temporary file beside the target, renamed over it
// only once everything was written, so a failed write never leaves half a file and a file the
// user has beside it (say "s.json.tmp") is never touched.
#pragma once
#include <cstdio>
#include <string>

namespace br {

class OutputFile {
 public:
  // Creates the temporary (hidden, named after the target and this process) in the target's
  // folder. Its mode: a new file's 0666 less the umask; a replaced file's permission bits
  // (mode & 0777: never its setuid, setgid or sticky bits). `what` names the file in messages
  // ("the image"). Throws OutputError.
  OutputFile(const std::string& path, const std::string& what);
  ~OutputFile();  // removes the temporary unless commit() renamed it
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  FILE* file() { return file_; }
  // Flushes, closes and renames the temporary over the target; throws OutputError.
  void commit();
  // Throws OutputError "cannot write <what> \"path\": why."
  [[noreturn]] void fail(const std::string& why) const;

 private:
  std::string target_, what_, name_;
  FILE* file_ = nullptr;
  bool committed_ = false;
};

}  // namespace br
