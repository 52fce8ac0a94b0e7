#include "state.hpp"

#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>

#include "diagnostics.hpp"
#include "scrim/base/error.hpp"

namespace scrim::icet {

namespace {

std::atomic<uint64_t> g_clock{0};

std::string hex(IceTEnum pname) { return cat("0x", std::hex, pname); }

template <typename T>
T read(const State::Value& v, IceTSizeType i) {
  T x;
  std::memcpy(&x, v.bytes.data() + sizeof(T) * static_cast<std::size_t>(i), sizeof(T));
  return x;
}

// A stored number as `To`. A floating-point value beyond `To`'s range (or NaN) is undefined
// behaviour in IceT's C cast; on x86-64, where ParaView runs, that cast gives the "integer
// indefinite" value: INT_MIN for a signed result, 0 for an unsigned one. So does this.
template <typename To, typename From>
To number_as(From x) {
  if constexpr (std::is_floating_point_v<From> && std::is_integral_v<To>) {
    const long double lo = static_cast<long double>(std::numeric_limits<To>::min());
    const long double hi = static_cast<long double>(std::numeric_limits<To>::max());
    const long double y = static_cast<long double>(x);
    if (std::isnan(x) || y <= lo - 1 || y >= hi + 1)
      return std::is_signed_v<To> ? std::numeric_limits<To>::min() : To{0};
    return static_cast<To>(x);
  } else {
    return static_cast<To>(x);
  }
}

template <typename To>
void convert(const State::Value& v, IceTEnum pname, To* out) {
  if (v.type == ICET_NULL) throw IceTFailure(ICET_INVALID_ENUM, cat("No such parameter, ", hex(pname), "."));
  for (IceTSizeType i = 0; i < v.entries; ++i) {
    switch (v.type) {
      case ICET_DOUBLE: out[i] = number_as<To>(read<IceTDouble>(v, i)); break;
      case ICET_FLOAT: out[i] = number_as<To>(read<IceTFloat>(v, i)); break;
      case ICET_INT: out[i] = number_as<To>(read<IceTInt>(v, i)); break;
      case ICET_BOOLEAN: out[i] = number_as<To>(read<IceTBoolean>(v, i)); break;
      default: throw IceTFailure(ICET_BAD_CAST, cat("Could not cast value for ", hex(pname), "."));
    }
  }
}

}  // namespace

uint64_t State::now() { return ++g_clock; }

State::Value& State::at(IceTEnum pname) {
  if (pname >= ICET_STATE_SIZE) throw IceTFailure(ICET_INVALID_ENUM, cat("No such parameter, ", hex(pname), "."));
  return values_[pname];
}

const State::Value& State::value(IceTEnum pname) const {
  if (pname >= ICET_STATE_SIZE) throw IceTFailure(ICET_INVALID_ENUM, cat("No such parameter, ", hex(pname), "."));
  return values_[pname];
}

void State::store(IceTEnum pname, IceTEnum type, const void* data, IceTSizeType entries, std::size_t width) {
  Value& v = at(pname);
  v.type = type;
  v.entries = entries;
  v.bytes.resize(width * static_cast<std::size_t>(entries));
  if (entries > 0) std::memcpy(v.bytes.data(), data, v.bytes.size());
  v.time = now();
}

void State::set_doubles(IceTEnum p, std::span<const IceTDouble> v) {
  store(p, ICET_DOUBLE, v.data(), static_cast<IceTSizeType>(v.size()), sizeof(IceTDouble));
}
void State::set_floats(IceTEnum p, std::span<const IceTFloat> v) {
  store(p, ICET_FLOAT, v.data(), static_cast<IceTSizeType>(v.size()), sizeof(IceTFloat));
}
void State::set_ints(IceTEnum p, std::span<const IceTInt> v) {
  store(p, ICET_INT, v.data(), static_cast<IceTSizeType>(v.size()), sizeof(IceTInt));
}
void State::set_booleans(IceTEnum p, std::span<const IceTBoolean> v) {
  store(p, ICET_BOOLEAN, v.data(), static_cast<IceTSizeType>(v.size()), sizeof(IceTBoolean));
}
void State::set_pointer(IceTEnum p, const void* ptr) { store(p, ICET_POINTER, &ptr, 1, sizeof(void*)); }

void State::clear(IceTEnum pname) {
  Value& v = at(pname);
  v = Value{};
  v.time = now();
}

void State::get_doubles(IceTEnum p, IceTDouble* out) const { convert(value(p), p, out); }
void State::get_floats(IceTEnum p, IceTFloat* out) const { convert(value(p), p, out); }
void State::get_ints(IceTEnum p, IceTInt* out) const { convert(value(p), p, out); }
void State::get_booleans(IceTEnum p, IceTBoolean* out) const { convert(value(p), p, out); }

void State::get_enums(IceTEnum p, IceTEnum* out) const {
  const Value& v = value(p);
  if (v.type == ICET_FLOAT || v.type == ICET_DOUBLE)
    throw IceTFailure(ICET_BAD_CAST, "Floating point values cannot be enumerations.");
  convert(v, p, out);
}

void State::get_pointers(IceTEnum p, void** out) const {
  const Value& v = value(p);
  if (v.type == ICET_NULL) throw IceTFailure(ICET_INVALID_ENUM, cat("No such parameter, ", hex(p), "."));
  if (v.type != ICET_POINTER) throw IceTFailure(ICET_BAD_CAST, cat("Could not cast value for ", hex(p), "."));
  for (IceTSizeType i = 0; i < v.entries; ++i) out[i] = read<void*>(v, i);
}

IceTInt State::integer(IceTEnum p) const {
  SCRIM_CHECK(value(p).entries >= 1);
  IceTInt x = 0;
  get_ints(p, &x);
  return x;
}
std::vector<IceTInt> State::integers(IceTEnum p) const {
  std::vector<IceTInt> out(static_cast<std::size_t>(value(p).entries));
  get_ints(p, out.data());
  return out;
}
IceTDouble State::real(IceTEnum p) const {
  SCRIM_CHECK(value(p).entries >= 1);
  IceTDouble x = 0;
  get_doubles(p, &x);
  return x;
}
std::vector<IceTDouble> State::reals(IceTEnum p) const {
  std::vector<IceTDouble> out(static_cast<std::size_t>(value(p).entries));
  get_doubles(p, out.data());
  return out;
}
std::vector<IceTFloat> State::floats(IceTEnum p) const {
  std::vector<IceTFloat> out(static_cast<std::size_t>(value(p).entries));
  get_floats(p, out.data());
  return out;
}
bool State::boolean(IceTEnum p) const {
  SCRIM_CHECK(value(p).entries >= 1);
  IceTBoolean b = ICET_FALSE;
  get_booleans(p, &b);
  return b != ICET_FALSE;
}
std::vector<IceTBoolean> State::booleans(IceTEnum p) const {
  std::vector<IceTBoolean> out(static_cast<std::size_t>(value(p).entries));
  get_booleans(p, out.data());
  return out;
}
void* State::pointer(IceTEnum p) const {
  void* x = nullptr;
  get_pointers(p, &x);
  return x;
}

void State::enable(IceTEnum pname, bool on) {
  if (pname < ICET_STATE_ENABLE_START || pname >= ICET_STATE_ENABLE_END)
    throw IceTFailure(ICET_INVALID_VALUE, cat("Bad value to ", on ? "icetEnable " : "icetDisable ", hex(pname)));
  set_boolean(pname, on);
}

bool State::enabled(IceTEnum pname) const {
  if (pname < ICET_STATE_ENABLE_START || pname >= ICET_STATE_ENABLE_END)
    throw IceTFailure(ICET_INVALID_VALUE, cat("Bad value to icetIsEnabled ", hex(pname)));
  return boolean(pname);
}

void State::copy_from(const State& src) {
  const uint64_t t = now();
  for (IceTEnum p = 0; p < ICET_STATE_SIZE; ++p) {
    if (p == ICET_RANK || p == ICET_NUM_PROCESSES || p == ICET_DATA_REPLICATION_GROUP ||
        p == ICET_DATA_REPLICATION_GROUP_SIZE || p == ICET_COMPOSITE_ORDER || p == ICET_PROCESS_ORDERS)
      continue;
    values_[p] = src.values_[p];
    values_[p].time = t;
  }
}

}  // namespace scrim::icet
