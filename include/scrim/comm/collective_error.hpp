// Failures across ranks. At a phase boundary every rank calls agree(): if any rank failed, all
// of them throw the same Error, naming the first failing rank and its message, so that every
// rank exits non-zero with one clear message and none hangs. A failure in the middle of
// communication, where other ranks may wait for messages that will never come, ends the whole
// job instead (abort_job).
#pragma once

#include <exception>
#include <string>

#include "scrim/comm/communicator.hpp"

namespace scrim::comm {

// Runs f(); whatever it throws is caught, and then every rank learns whether some rank failed.
// All ranks throw Error("rank R: message") for the lowest failing rank R; on success returns
// normally everywhere. Must be called by every rank of `c`.
template <typename F>
void collectively(const Communicator& c, F&& f);

// The agreement step alone: `failure` is this rank's message, empty when it succeeded.
void agree(const Communicator& c, const std::string& failure);

// Prints "scrim: error: rank R: message" and ends the job: every rank of it (MPI_Abort), or, not
// running under MPI, this process (exit status 1). For a failure where other ranks may wait for
// messages that will never come; a program that embeds scrim must not reach it (it never returns).
[[noreturn]] void abort_job(const Communicator& c, const std::string& message);

template <typename F>
void collectively(const Communicator& c, F&& f) {
  std::string failure;
  try {
    f();
  } catch (const std::bad_alloc&) {
    failure = "out of memory";
  } catch (const std::exception& e) {
    failure = e.what();
    if (failure.empty()) failure = "unknown error";
  }
  agree(c, failure);
}

}  // namespace scrim::comm
