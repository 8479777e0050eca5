#include "io/particle_csv.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <numeric>

#include "core/error.hpp"
#include "io/files.hpp"
#include "state/diameter_limits.hpp"

namespace wetdem::io {

namespace {

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t k = 0; k <= line.size(); ++k) {
    if (k == line.size() || line[k] == ',') {
      out.push_back(trim(std::string_view(line).substr(start, k - start)));
      start = k + 1;
    }
  }
  return out;
}

}  // namespace

std::vector<ParticleSpec> parse_particles_csv(const std::string& text, const std::string& name) {
  static const std::array<const char*, 7> cols = {"x", "y", "vx", "vy", "omega", "d", "group"};
  std::vector<ParticleSpec> out;
  std::array<int, 7> at{};
  at.fill(-1);
  std::size_t pos = 0, lineno = 0;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // a UTF-8 byte order mark (spreadsheet exports)
  bool header = false;
  std::size_t ncols = 0, header_line = 0;
  while (pos < text.size()) {
    std::size_t e = text.find('\n', pos);
    if (e == std::string::npos) e = text.size();
    std::string line = text.substr(pos, e - pos);
    pos = e + 1;
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto f = split(t);
    if (!header) {
      ncols = f.size();
      bool have_id = false;
      for (std::size_t k = 0; k < f.size(); ++k) {
        if (f[k] == "id") {  // final_state.csv has one: ignored, a row's id is its position
          if (have_id) throw InputError(fmt::format("{}:{}: column 'id' appears twice in the header", name, lineno));
          have_id = true;
          continue;
        }
        auto it = std::find_if(cols.begin(), cols.end(), [&](const char* c) { return f[k] == c; });
        if (it == cols.end())
          throw InputError(
              fmt::format("{}:{}: unknown column '{}' in the header; expected the columns x,y,vx,vy,omega,d,group "
                          "(in any order; an 'id' column is ignored)",
                          name, lineno, f[k]));
        const auto idx = static_cast<std::size_t>(it - cols.begin());
        if (at[idx] >= 0)
          throw InputError(fmt::format("{}:{}: column '{}' appears twice in the header", name, lineno, f[k]));
        at[idx] = static_cast<int>(k);
      }
      for (std::size_t c = 0; c < cols.size(); ++c)
        if (at[c] < 0)
          throw InputError(
              fmt::format("{}:{}: the header lacks column '{}'; expected the columns x,y,vx,vy,omega,d,group", name,
                          lineno, cols[c]));
      header = true;
      header_line = lineno;
      continue;
    }
    if (f.size() != ncols)
      throw InputError(fmt::format("{}:{}: {} fields, the header (line {}) has {} columns", name, lineno, f.size(),
                                   header_line, ncols));
    ParticleSpec p;
    double v[6];
    for (std::size_t c = 0; c < 6; ++c) {
      const std::string& s = f[static_cast<std::size_t>(at[c])];
      double x = 0;
      // from_chars takes no '+': "+0.5" is a number all the same
      const std::size_t skip = s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+' ? 1 : 0;
      const auto r = std::from_chars(s.data() + skip, s.data() + s.size(), x);
      if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(x))
        throw InputError(
            fmt::format("{}:{}: column '{}' = '{}' is not a finite number", name, lineno, cols[c], shortened(s)));
      v[c] = x;
    }
    p.x = v[0];
    p.y = v[1];
    p.vx = v[2];
    p.vy = v[3];
    p.omega = v[4];
    p.d = v[5];
    if (!(p.d > 0.0)) throw InputError(fmt::format("{}:{}: column 'd' = {} must be > 0", name, lineno, p.d));
    if (!(p.d >= kMinDiameter && p.d <= kMaxDiameter))
      throw InputError(
          fmt::format("{}:{}: column 'd' = {}: diameters are in units of the mean diameter d̄ (about 1), "
                      "allowed {:g} ≤ d ≤ {:g} (a disk's mass ∝ d² and inertia ∝ d⁴ must be representable); "
                      "check the file's units",
                      name, lineno, p.d, kMinDiameter, kMaxDiameter));
    const std::string& g = f[static_cast<std::size_t>(at[6])];
    if (g == "system")
      p.group = Group::system;
    else if (g == "fixed")
      p.group = Group::fixed;
    else if (g == "driven")
      p.group = Group::driven;
    else
      throw InputError(
          fmt::format("{}:{}: column 'group' = '{}' is not one of system, fixed, driven", name, lineno, g));
    if (p.group == Group::fixed) p.vx = p.vy = p.omega = 0.0;
    out.push_back(p);
  }
  if (!header)
    throw InputError(
        fmt::format("{}: empty file (no header, no rows): expected a header x,y,vx,vy,omega,d,group and one row "
                    "per particle",
                    name));
  if (out.empty())
    throw InputError(fmt::format("{}: the header (line {}) is followed by no particle rows: nothing to simulate", name,
                                 header_line));
  const bool any_system =
      std::any_of(out.begin(), out.end(), [](const ParticleSpec& s) { return s.group == Group::system; });
  if (!any_system) throw InputError(fmt::format("{}: no particle has group 'system': nothing to simulate", name));
  return out;
}

std::vector<ParticleSpec> read_particles_csv(const std::string& path) {
  check_input_file(path, "particles.file", "a CSV file");
  if (!file_exists(path)) throw InputError(fmt::format("particles.file '{}' does not exist", path));
  return parse_particles_csv(read_file(path), path);
}

std::string final_state_csv(const Particles& p) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  std::string s = csv_header({"id", "x", "y", "vx", "vy", "omega", "d", "group"});
  for (std::size_t k : order) {
    CsvRow r;
    r.add(static_cast<std::int64_t>(p.id[k]))
        .add(p.x[k])
        .add(p.y[k])
        .add(p.vx[k])
        .add(p.vy[k])
        .add(p.omega[k])
        .add(p.d[k]);
    r.add(std::string(group_name(p.group[k])));
    s += r.str();
  }
  return s;
}

}  // namespace wetdem::io
