// icetDiagnostics and icetGetError, and the reporting behind them: IceT keeps one pending error
// per process (the most severe since the last icetGetError) and prints each diagnostic that the
// context's level asks for, on every rank (ICET_DIAG_ALL_NODES) or on rank 0 only.
#include "diagnostics.hpp"

#include <cstdio>

#include "context.hpp"

namespace scrim::icet {

namespace {

IceTEnum g_error = ICET_NO_ERROR;
IceTBitField g_error_level = 0;

}  // namespace

void raise_diagnostic(IceTEnum code, IceTBitField level, const std::string& message) {
  IceTContextStruct* c = current_context();
  if (!c) {
    std::printf("PANIC: diagnostic raised when no context was current: %s\n", message.c_str());
    std::fflush(stdout);
    return;
  }
  if (g_error == ICET_NO_ERROR || level < g_error_level) {
    g_error = code;
    g_error_level = level;
  }
  IceTInt mask = 0, rank = 0;
  try {
    mask = c->state.integer(ICET_DIAGNOSTIC_LEVEL);
    rank = c->state.integer(ICET_RANK);
  } catch (...) {
    return;  // a context being built has no level yet
  }
  const IceTBitField diag = static_cast<IceTBitField>(mask);
  if ((diag & level) != level) return;
  std::string prefix;
  if (diag & ICET_DIAG_ALL_NODES)
    prefix = "ICET," + std::to_string(rank) + ":";
  else if (rank == 0)
    prefix = "ICET:";
  else
    return;
  switch (level & 0xFF) {
    case ICET_DIAG_ERRORS: prefix += "ERROR:"; break;
    case ICET_DIAG_WARNINGS: prefix += "WARNING:"; break;
    case ICET_DIAG_DEBUG: prefix += "DEBUG:"; break;
    default: break;
  }
  std::printf("%s %s\n", prefix.c_str(), message.c_str());
  std::fflush(stdout);
}

}  // namespace scrim::icet

using namespace scrim::icet;

IceTEnum icetGetError(void) {
  const IceTEnum e = g_error;
  g_error = ICET_NO_ERROR;
  return e;
}

void icetDiagnostics(IceTBitField mask) {
  guarded([&] { state().set_int(ICET_DIAGNOSTIC_LEVEL, static_cast<IceTInt>(mask)); });
}
