#include "run/schema.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>

#include "io/files.hpp"

namespace wetdem::run {

std::string cell_text(const Cell& c) {
  if (const auto* d = std::get_if<double>(&c)) return io::num(*d);
  if (const auto* i = std::get_if<std::int64_t>(&c)) return std::to_string(*i);
  if (const auto* b = std::get_if<bool>(&c)) return *b ? "true" : "false";
  return std::get<std::string>(c);
}

double cell_number(const Cell& c) {
  if (const auto* d = std::get_if<double>(&c)) return *d;
  if (const auto* i = std::get_if<std::int64_t>(&c)) return static_cast<double>(*i);
  return std::nan("");
}

double parse_real(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);
}
std::int64_t parse_int(const std::string& s) {
  return std::strtoll(s.c_str(), nullptr, 10);
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> f;
  std::size_t a = 0;
  for (std::size_t k = 0; k <= line.size(); ++k)
    if (k == line.size() || line[k] == ',') {
      f.push_back(line.substr(a, k - a));
      a = k + 1;
    }
  return f;
}

std::string markdown_table(const std::vector<ColumnDoc>& cols, const std::string& first) {
  auto esc = [](const std::string& t) {
    std::string o;
    for (char c : t) o += c == '|' ? std::string("\\|") : std::string(1, c);
    return o;
  };
  bool scoped = false;
  for (const auto& c : cols) scoped = scoped || !c.scope.empty();
  std::string out = "| " + first + " | unit | meaning | computed as | paper |" + (scoped ? " written by |" : "") +
                    "\n|---|---|---|---|---|" + (scoped ? "---|" : "") + "\n";
  for (const auto& c : cols) {
    out += fmt::format("| `{}` | {} | {} | {} | {} |", c.name, esc(c.unit), esc(c.meaning), esc(c.how), esc(c.paper));
    if (scoped) out += fmt::format(" {} |", c.scope.empty() ? std::string("every run") : esc(c.scope));
    out += "\n";
  }
  return out;
}

}  // namespace wetdem::run
