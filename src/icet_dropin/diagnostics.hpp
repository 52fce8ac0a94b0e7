// IceT's diagnostics: errors and warnings are reported the way IceT reports them (printed to
// stdout as "ICET,<rank>:ERROR: …" according to ICET_DIAGNOSTIC_LEVEL, remembered for
// icetGetError), and every C entry point turns a C++ exception into such an error, so that no
// exception crosses into the application.
#pragma once

#include <IceT.h>

#include <stdexcept>
#include <string>

namespace scrim::icet {

// A failure with the IceT error code it is reported under (ICET_INVALID_VALUE, …).
class IceTFailure : public std::runtime_error {
 public:
  IceTFailure(IceTEnum code, const std::string& message) : std::runtime_error(message), code_(code) {}
  IceTEnum code() const { return code_; }

 private:
  IceTEnum code_;
};

// `level` is ICET_DIAG_ERRORS, ICET_DIAG_WARNINGS or ICET_DIAG_DEBUG. Needs a current context
// for the diagnostic level and the rank; without one the message is printed as IceT's "PANIC".
void raise_diagnostic(IceTEnum code, IceTBitField level, const std::string& message);
inline void raise_error(IceTEnum code, const std::string& message) { raise_diagnostic(code, ICET_DIAG_ERRORS, message); }
inline void raise_warning(IceTEnum code, const std::string& message) {
  raise_diagnostic(code, ICET_DIAG_WARNINGS, message);
}

// Runs the body of a C entry point: what it throws becomes an IceT error and `fallback` is
// returned, as IceT returns a null or zero value after raising an error.
template <typename R, typename Body>
R guarded(R fallback, Body&& body) noexcept {
  try {
    return body();
  } catch (const IceTFailure& e) {
    raise_error(e.code(), e.what());
  } catch (const std::bad_alloc&) {
    raise_error(ICET_OUT_OF_MEMORY, "scrim: out of memory");
  } catch (const std::exception& e) {
    raise_error(ICET_INVALID_OPERATION, std::string("scrim: error: ") + e.what());
  } catch (...) {
    raise_error(ICET_SANITY_CHECK_FAIL, "scrim: unknown failure");
  }
  return fallback;
}

template <typename Body>
void guarded(Body&& body) noexcept {
  guarded(0, [&] {
    body();
    return 0;
  });
}

}  // namespace scrim::icet
