#pragma once
// Helpers shared by the config units (not part of the config API): the registry's
// sections, "unknown key" messages, and the number format of values.
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/config.hpp"

namespace wetdem::config::detail {

/// "[scenario], [particles], ..." for messages.
std::string section_list(const Registry& keys);
/// The nearest section name within edit distance 3, or "".
std::string suggest_section(const Registry& keys, const std::string& s);
/// "unknown key" with a suggestion, or else the keys of its section (or the sections).
InputError unknown_key(const Registry& keys, const std::string& origin, const std::string& key);
/// A real value as written in configs: 2000.0, 0.02, 1e-08.
std::string fmt_real(double v);

}  // namespace wetdem::config::detail
