#include "dev_api.hpp"

#include <cstdarg>
#include <cstdio>
#include <span>
#include <vector>

#include "context.hpp"
#include "diagnostics.hpp"

using namespace scrim::icet;

namespace {
template <typename T>
std::span<const T> entries(const T* data, IceTSizeType n) {
  return {data, static_cast<std::size_t>(n > 0 ? n : 0)};
}
}  // namespace

void icetStateSetDoublev(IceTEnum p, IceTSizeType n, const IceTDouble* d) {
  guarded([&] { state().set_doubles(p, entries(d, n)); });
}
void icetStateSetFloatv(IceTEnum p, IceTSizeType n, const IceTFloat* d) {
  guarded([&] { state().set_floats(p, entries(d, n)); });
}
void icetStateSetIntegerv(IceTEnum p, IceTSizeType n, const IceTInt* d) {
  guarded([&] { state().set_ints(p, entries(d, n)); });
}
void icetStateSetBooleanv(IceTEnum p, IceTSizeType n, const IceTBoolean* d) {
  guarded([&] { state().set_booleans(p, entries(d, n)); });
}
void icetStateSetPointerv(IceTEnum p, IceTSizeType n, const IceTVoid** d) {
  guarded([&] {
    if (n != 1) throw IceTFailure(ICET_INVALID_VALUE, "scrim's IceT keeps one pointer per parameter.");
    state().set_pointer(p, d[0]);
  });
}
void icetStateSetDouble(IceTEnum p, IceTDouble v) { icetStateSetDoublev(p, 1, &v); }
void icetStateSetFloat(IceTEnum p, IceTFloat v) { icetStateSetFloatv(p, 1, &v); }
void icetStateSetInteger(IceTEnum p, IceTInt v) { icetStateSetIntegerv(p, 1, &v); }
void icetStateSetBoolean(IceTEnum p, IceTBoolean v) { icetStateSetBooleanv(p, 1, &v); }
void icetStateSetPointer(IceTEnum p, const IceTVoid* v) {
  guarded([&] { state().set_pointer(p, v); });
}
IceTEnum icetStateGetType(IceTEnum p) {
  return guarded<IceTEnum>(ICET_NULL, [&] { return state().value(p).type; });
}
IceTSizeType icetStateGetNumEntries(IceTEnum p) {
  return guarded<IceTSizeType>(0, [&] { return state().value(p).entries; });
}

void icetRaiseDiagnostic(IceTEnum type, IceTBitField level, const char*, int, const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::vector<char> text(static_cast<std::size_t>(n > 0 ? n : 0) + 1);
  std::vsnprintf(text.data(), text.size(), format, again);
  va_end(again);
  raise_diagnostic(type, level, text.data());
}
