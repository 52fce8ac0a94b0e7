// The voxel types scrim reads, their sizes and names, and a dispatcher from the runtime type to
// a template.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "scrim/base/error.hpp"

namespace scrim::volume {

enum class ScalarType { UInt8, Int8, UInt16, Int16, UInt32, Int32, Float32, Float64 };

std::size_t scalar_size(ScalarType type);
// Canonical name: uint8, int8, uint16, int16, uint32, int32, float32, float64.
std::string_view scalar_name(ScalarType type);
bool is_floating(ScalarType type);
// Our names plus every NRRD spelling ("unsigned char", "uchar", "short", "float", ...).
std::optional<ScalarType> parse_scalar_type(std::string_view name);
// Same, throwing Error that lists the accepted names.
ScalarType scalar_type_from(std::string_view name, std::string_view context);

// Calls f(T{}) with T the C++ type of `type`.
template <typename F>
decltype(auto) dispatch(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::UInt8: return f(uint8_t{});
    case ScalarType::Int8: return f(int8_t{});
    case ScalarType::UInt16: return f(uint16_t{});
    case ScalarType::Int16: return f(int16_t{});
    case ScalarType::UInt32: return f(uint32_t{});
    case ScalarType::Int32: return f(int32_t{});
    case ScalarType::Float32: return f(float{});
    case ScalarType::Float64: return f(double{});
  }
  throw InternalError("unknown ScalarType");
}

}  // namespace scrim::volume
