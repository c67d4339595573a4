// The two JSON scalars every report of decal writes: numbers with full precision (%.17g,
// null when not finite) and strings with the escapes JSON requires.
#pragma once
#include <string>

namespace decal {

std::string json_number(double v);
std::string json_string(const std::string& s);

}  // namespace decal
