// One verdict for all ranks: run a step that may fail on some ranks only (a file one node cannot
// read, a brick that will not load), then agree before the next collective, so every rank
// throws the same error (the lowest failing rank's) and no rank is left waiting in a collective.
#pragma once
#include <string>

#include "core/Communicator.h"
#include "core/Error.h"

namespace br {

template <typename F>
void agree(Communicator& comm, F&& step) {
  bool failed = false;
  std::string message;  // first character: 'u' usage, 'i' input, 'o' output
  try {
    step();
  } catch (const UsageError& e) {
    failed = true, message = std::string("u") + e.what();
  } catch (const OutputError& e) {
    failed = true, message = std::string("o") + e.what();
  } catch (const Error& e) {
    failed = true, message = std::string("i") + e.what();
  } catch (const std::bad_alloc&) {
    failed = true, message = "iout of memory on rank " + std::to_string(comm.rank()) +
                             ": the brick or image is too large for this node";
  }
  if (!comm.anyFailed(failed, message)) return;
  std::string what = message.substr(1);
  if (message[0] == 'u') throw UsageError(what);
  if (message[0] == 'o') throw OutputError(what);
  throw InputError(what);
}

}  // namespace br
