#include "scrim/volume/scalar_type.hpp"

#include <utility>

#include "scrim/base/strings.hpp"

namespace scrim::volume {

std::size_t scalar_size(ScalarType type) {
  return dispatch(type, [](auto v) { return sizeof(v); });
}

std::string_view scalar_name(ScalarType type) {
  switch (type) {
    case ScalarType::UInt8: return "uint8";
    case ScalarType::Int8: return "int8";
    case ScalarType::UInt16: return "uint16";
    case ScalarType::Int16: return "int16";
    case ScalarType::UInt32: return "uint32";
    case ScalarType::Int32: return "int32";
    case ScalarType::Float32: return "float32";
    case ScalarType::Float64: return "float64";
  }
  return "?";
}

bool is_floating(ScalarType type) {
  return type == ScalarType::Float32 || type == ScalarType::Float64;
}

std::optional<ScalarType> parse_scalar_type(std::string_view name) {
  // Our names and the NRRD spellings (teem.sourceforge.net/nrrd/format.html#type).
  static const std::pair<const char*, ScalarType> names[] = {
      {"uint8", ScalarType::UInt8},          {"uchar", ScalarType::UInt8},
      {"unsigned char", ScalarType::UInt8},  {"uint8_t", ScalarType::UInt8},
      {"int8", ScalarType::Int8},            {"signed char", ScalarType::Int8},
      {"int8_t", ScalarType::Int8},          {"char", ScalarType::Int8},
      {"uint16", ScalarType::UInt16},        {"ushort", ScalarType::UInt16},
      {"unsigned short", ScalarType::UInt16}, {"unsigned short int", ScalarType::UInt16},
      {"uint16_t", ScalarType::UInt16},      {"int16", ScalarType::Int16},
      {"short", ScalarType::Int16},          {"short int", ScalarType::Int16},
      {"signed short", ScalarType::Int16},   {"signed short int", ScalarType::Int16},
      {"int16_t", ScalarType::Int16},        {"uint32", ScalarType::UInt32},
      {"uint", ScalarType::UInt32},          {"unsigned int", ScalarType::UInt32},
      {"uint32_t", ScalarType::UInt32},      {"int32", ScalarType::Int32},
      {"int", ScalarType::Int32},            {"signed int", ScalarType::Int32},
      {"int32_t", ScalarType::Int32},        {"float32", ScalarType::Float32},
      {"float", ScalarType::Float32},        {"float64", ScalarType::Float64},
      {"double", ScalarType::Float64},
  };
  std::string key = to_lower(trim(name));
  // Collapse runs of blanks: "unsigned  char" is still unsigned char.
  std::string norm;
  for (char c : key)
    if (c != ' ' || (!norm.empty() && norm.back() != ' ')) norm.push_back(c);
  for (const auto& [n, t] : names)
    if (norm == n) return t;
  return std::nullopt;
}

ScalarType scalar_type_from(std::string_view name, std::string_view context) {
  if (auto t = parse_scalar_type(name)) return *t;
  std::string lower = to_lower(trim(name));
  if (lower.find("long") != std::string::npos || lower.find("64") != std::string::npos)
    throw Error(cat(context, ": 64-bit integer voxels ('", trim(name),
                    "') are not supported; convert the data to int32 or float64"));
  throw Error(cat(context, ": unknown voxel type '", trim(name),
                  "'; use one of uint8, int8, uint16, int16, uint32, int32, float32, float64"));
}

}  // namespace scrim::volume
