// icetGet*v, icetEnable, icetDisable and icetIsEnabled on the current context's state.
#include "context.hpp"
#include "diagnostics.hpp"

using namespace scrim::icet;

void icetGetDoublev(IceTEnum pname, IceTDouble* params) {
  guarded([&] { state().get_doubles(pname, params); });
}
void icetGetFloatv(IceTEnum pname, IceTFloat* params) {
  guarded([&] { state().get_floats(pname, params); });
}
void icetGetIntegerv(IceTEnum pname, IceTInt* params) {
  guarded([&] { state().get_ints(pname, params); });
}
void icetGetBooleanv(IceTEnum pname, IceTBoolean* params) {
  guarded([&] { state().get_booleans(pname, params); });
}
void icetGetEnumv(IceTEnum pname, IceTEnum* params) {
  guarded([&] { state().get_enums(pname, params); });
}
void icetGetBitFieldv(IceTEnum pname, IceTBitField* params) {
  guarded([&] { state().get_enums(pname, params); });
}
void icetGetPointerv(IceTEnum pname, IceTVoid** params) {
  guarded([&] { state().get_pointers(pname, params); });
}

void icetEnable(IceTEnum pname) {
  guarded([&] { state().enable(pname, true); });
}
void icetDisable(IceTEnum pname) {
  guarded([&] { state().enable(pname, false); });
}
IceTBoolean icetIsEnabled(IceTEnum pname) {
  return guarded<IceTBoolean>(ICET_FALSE, [&] { return state().enabled(pname) ? ICET_TRUE : ICET_FALSE; });
}
