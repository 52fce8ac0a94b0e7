// String helpers for the textual formats scrim reads (NRRD headers, volume specs, lists).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace scrim {

std::string_view trim(std::string_view s);
std::string to_lower(std::string_view s);
bool starts_with_icase(std::string_view s, std::string_view prefix);
// Splits on any of `separators`, dropping empty pieces.
std::vector<std::string> split(std::string_view s, std::string_view separators);

// Parses the whole of `text` as a number; throws Error naming `what` otherwise.
double parse_double(std::string_view text, std::string_view what);
long long parse_integer(std::string_view text, std::string_view what);
// `v` with the digits that tell it from a nearby bound, for messages (%.10g: 1.0000001, not "1").
std::string precise(double v);
// "1,2,3" (or spaces) into exactly `count` numbers (count 0: any number), naming `what` on error.
std::vector<double> parse_doubles(std::string_view text, std::size_t count, std::string_view what);

}  // namespace scrim
