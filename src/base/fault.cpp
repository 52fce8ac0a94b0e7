#include "scrim/base/fault.hpp"

#include <cstdlib>

#include "scrim/base/error.hpp"

namespace scrim {

void maybe_inject_fault(const std::string& phase, int rank) {
  const char* spec = std::getenv("SCRIM_INJECT_FAULT");
  if (!spec || cat(phase, ":", rank) != spec) return;
  throw Error(cat("injected fault in ", phase, " on rank ", rank, " (SCRIM_INJECT_FAULT)"));
}

}  // namespace scrim
