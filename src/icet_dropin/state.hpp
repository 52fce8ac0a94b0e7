// IceT's state: one table of typed values per context, indexed by parameter name (ICET_RANK,
// ICET_TILE_VIEWPORTS, …, every name below ICET_STATE_SIZE), each with the time it was last
// set. Applications read it through icetGet*v, which convert between types as IceT does.
#pragma once

#include <IceT.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace scrim::icet {

class State {
 public:
  struct Value {
    IceTEnum type = ICET_NULL;
    IceTSizeType entries = 0;
    std::vector<std::byte> bytes;
    uint64_t time = 0;  // when it was last set (a counter shared by every context, as IceT's)
  };

  void set_doubles(IceTEnum pname, std::span<const IceTDouble> v);
  void set_floats(IceTEnum pname, std::span<const IceTFloat> v);
  void set_ints(IceTEnum pname, std::span<const IceTInt> v);
  void set_booleans(IceTEnum pname, std::span<const IceTBoolean> v);
  void set_pointer(IceTEnum pname, const void* p);
  void set_double(IceTEnum pname, IceTDouble v) { set_doubles(pname, {&v, 1}); }
  void set_float(IceTEnum pname, IceTFloat v) { set_floats(pname, {&v, 1}); }
  void set_int(IceTEnum pname, IceTInt v) { set_ints(pname, {&v, 1}); }
  void set_boolean(IceTEnum pname, bool v) {
    const IceTBoolean b = v ? ICET_TRUE : ICET_FALSE;
    set_booleans(pname, {&b, 1});
  }
  // A value that is no longer set (icetGet*v then reports "no such parameter").
  void clear(IceTEnum pname);

  // icetGet*v: every entry converted to the caller's type. Throws IceTFailure as IceT raises
  // its errors: ICET_INVALID_ENUM for a name that is not set, ICET_BAD_CAST for a pointer read
  // as a number (or a number as a pointer, or a floating-point value as an enumeration).
  void get_doubles(IceTEnum pname, IceTDouble* out) const;
  void get_floats(IceTEnum pname, IceTFloat* out) const;
  void get_ints(IceTEnum pname, IceTInt* out) const;
  void get_booleans(IceTEnum pname, IceTBoolean* out) const;
  void get_enums(IceTEnum pname, IceTEnum* out) const;  // also bit fields
  void get_pointers(IceTEnum pname, void** out) const;

  // Typed reads for the library itself (the value must be set).
  IceTInt integer(IceTEnum pname) const;
  std::vector<IceTInt> integers(IceTEnum pname) const;
  IceTDouble real(IceTEnum pname) const;
  std::vector<IceTDouble> reals(IceTEnum pname) const;
  std::vector<IceTFloat> floats(IceTEnum pname) const;
  bool boolean(IceTEnum pname) const;
  std::vector<IceTBoolean> booleans(IceTEnum pname) const;
  void* pointer(IceTEnum pname) const;
  const Value& value(IceTEnum pname) const;

  // icetEnable / icetDisable / icetIsEnabled: names between ICET_STATE_ENABLE_START and _END.
  void enable(IceTEnum pname, bool on);
  bool enabled(IceTEnum pname) const;

  // icetCopyState: every value but those tied to the communicator (rank, process count, data
  // replication group, composite order), which stay the destination's.
  void copy_from(const State& src);

  // The counter the time stamps come from.
  static uint64_t now();

 private:
  Value& at(IceTEnum pname);
  void store(IceTEnum pname, IceTEnum type, const void* data, IceTSizeType entries, std::size_t width);
  std::array<Value, ICET_STATE_SIZE> values_;
};

}  // namespace scrim::icet
