// An IceT context: its state, its communicator and what compositing keeps between frames, and
// the current context that every IceT call works on. IceT's interface is built on a current
// context (icetSetContext), so this one pointer per process is part of the interface, not a
// choice of ours.
#pragma once

#include <IceT.h>

#include <cstdint>
#include <memory>

#include "state.hpp"

namespace scrim::icet {
class Compositing;
}

struct IceTContextStruct {
  static constexpr uint32_t kMark = 0x12358D15;
  IceTContextStruct();
  ~IceTContextStruct();
  uint32_t mark = kMark;
  scrim::icet::State state;
  IceTCommunicator communicator = ICET_COMM_NULL;  // IceT's duplicate of the one the context was made with
  std::unique_ptr<scrim::icet::Compositing> compositing;
};

namespace scrim::icet {

// The current context, or null.
IceTContextStruct* current_context();
// The current context; throws IceTFailure when there is none.
IceTContextStruct& context();
inline State& state() { return context().state; }

// IceT's defaults for a new context (icetStateSetDefaults).
void set_defaults(State& s, int rank, int size);

}  // namespace scrim::icet
