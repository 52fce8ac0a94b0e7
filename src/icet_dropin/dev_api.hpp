// The few functions of IceT's developer interface (IceTDevState.h, IceTDevDiagnostics.h) that
// the core exports, as IceT's core does: the OpenGL layer (libvtkIceTGL) keeps its state through
// them, and so may an application's own render layer. Signatures as in IceT 2.2.
#pragma once

#include <IceT.h>

extern "C" {
void icetStateSetDoublev(IceTEnum pname, IceTSizeType num_entries, const IceTDouble* data);
void icetStateSetFloatv(IceTEnum pname, IceTSizeType num_entries, const IceTFloat* data);
void icetStateSetIntegerv(IceTEnum pname, IceTSizeType num_entries, const IceTInt* data);
void icetStateSetBooleanv(IceTEnum pname, IceTSizeType num_entries, const IceTBoolean* data);
void icetStateSetPointerv(IceTEnum pname, IceTSizeType num_entries, const IceTVoid** data);
void icetStateSetDouble(IceTEnum pname, IceTDouble value);
void icetStateSetFloat(IceTEnum pname, IceTFloat value);
void icetStateSetInteger(IceTEnum pname, IceTInt value);
void icetStateSetBoolean(IceTEnum pname, IceTBoolean value);
void icetStateSetPointer(IceTEnum pname, const IceTVoid* value);
IceTEnum icetStateGetType(IceTEnum pname);
IceTSizeType icetStateGetNumEntries(IceTEnum pname);
void icetRaiseDiagnostic(IceTEnum type, IceTBitField level, const char* file, int line, const char* format, ...);
}
