// One verdict for all ranks: run a step that may fail on some ranks only (a file one node cannot
// read, a brick that will not load), then agree before the next collective, so every rank
// throws the same error (the lowest failing rank's) and no rank is left waiting in a collective.
#pragma once
#include <new>
#include <string>

#include "core/Communicator.h"
#include "core/Error.h"

namespace br {

// What `step` concluded on this rank. An InternalError (a bug) is not caught: it ends the rank.
template <typename F>
Verdict verdictOf(const Communicator& comm, F&& step) {
  try {
    step();
  } catch (const UsageError& e) {
    return {Verdict::Kind::Usage, e.what()};
  } catch (const OutputError& e) {
    return {Verdict::Kind::Output, e.what()};
  } catch (const Error& e) {
    return {Verdict::Kind::Input, e.what()};
  } catch (const std::bad_alloc&) {
    return {Verdict::Kind::Input, "out of memory on rank " + std::to_string(comm.rank()) +
                                      ": the brick or image is too large for this node"};
  }
  return {};
}

// Runs `step`, agrees with every rank, and throws the lowest failing rank's error on every rank.
template <typename F>
void agree(Communicator& comm, F&& step) {
  const Verdict v = comm.firstFailure(verdictOf(comm, step));
  switch (v.kind) {
    case Verdict::Kind::Ok:
      return;
    case Verdict::Kind::Usage:
      throw UsageError(v.message);
    case Verdict::Kind::Output:
      throw OutputError(v.message);
    case Verdict::Kind::Input:
      throw InputError(v.message);
    case Verdict::Kind::Internal:
      break;
  }
  throw InternalError(v.message);
}

}  // namespace br
