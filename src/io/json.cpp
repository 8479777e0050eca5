#include "io/json.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "io/files.hpp"

namespace wetdem::io {

namespace {

void put(const JsonDoc& j, int depth, std::string& out) {
  const auto indent = [&](int d) { return "\n" + std::string(static_cast<std::size_t>(2 * d), ' '); };
  switch (j.type()) {
    case JsonDoc::value_t::object:
    case JsonDoc::value_t::array: {
      const bool obj = j.is_object();
      out += obj ? '{' : '[';
      bool first = true;
      for (auto it = j.begin(); it != j.end(); ++it) {
        out += first ? "" : ",";
        first = false;
        out += indent(depth + 1);
        if (obj) out += JsonDoc(it.key()).dump(-1, ' ', false, JsonDoc::error_handler_t::replace) + ": ";
        put(*it, depth + 1, out);
      }
      if (!first) out += indent(depth);
      out += obj ? '}' : ']';
      return;
    }
    case JsonDoc::value_t::number_float: {
      const double v = j.get<double>();
      // "-0" would read back as the integer 0: keep the sign of a negative zero
      out += !std::isfinite(v) ? "null" : (v == 0 && std::signbit(v)) ? "-0.0" : num(v);
      return;
    }
    case JsonDoc::value_t::number_integer:
      out += std::to_string(j.get<std::int64_t>());
      return;
    case JsonDoc::value_t::number_unsigned:
      out += std::to_string(j.get<std::uint64_t>());
      return;
    default:
      out += j.dump(-1, ' ', false, JsonDoc::error_handler_t::replace);
      return;  // strings, booleans, null
  }
}

}  // namespace

std::string json_text(const JsonDoc& j) {
  std::string out;
  put(j, 0, out);
  return out + "\n";
}

JsonDoc parse_json(const std::string& text, const std::string& source) {
  try {
    return JsonDoc::parse(text);
  } catch (const JsonDoc::exception& e) {
    throw RuntimeError(fmt::format("{}: malformed JSON: {}", source, e.what()));
  }
}

}  // namespace wetdem::io
