#include "support/test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <thread>

#include "core/rng.hpp"
#include "scenario/scenario.hpp"

namespace wetdem::test {

config::Tree tree(const std::vector<std::string>& sets) {
  config::Tree t = config_tree();
  for (const auto& s : sets) config::apply_override(s, t);
  return t;
}

SimConfig particles_config(const std::vector<std::string>& sets) {
  std::vector<std::string> all = {"scenario.type=particles", "particles.file=unused.csv", "time.t_end=1"};
  all.insert(all.end(), sets.begin(), sets.end());
  return resolve(tree(all));
}

std::vector<ParticleSpec> random_gas(std::uint64_t seed, std::size_t n, double lx, double ly, double dmin, double dmax,
                                     double speed, double min_gap) {
  Rng rng(seed);
  std::vector<ParticleSpec> out;
  std::size_t tries = 0;
  while (out.size() < n) {
    if (++tries > 1000000) throw std::runtime_error("random_gas: could not place particles; lower the density");
    ParticleSpec p;
    p.d = rng.uniform(dmin, dmax);
    p.x = rng.uniform(0.0, lx);
    p.y = rng.uniform(0.0, ly);
    bool ok = true;
    for (const auto& q : out) {
      double dx = p.x - q.x, dy = p.y - q.y;
      dx -= lx * std::nearbyint(dx / lx);
      dy -= ly * std::nearbyint(dy / ly);
      const double c = 0.5 * (p.d + q.d) + min_gap;
      if (dx * dx + dy * dy < c * c) {
        ok = false;
        break;
      }
    }
    if (!ok) continue;
    const double a = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double s = speed * rng.uniform();
    p.vx = s * std::cos(a);
    p.vy = s * std::sin(a);
    p.omega = rng.uniform(-speed, speed);
    out.push_back(p);
  }
  return out;
}

std::vector<ParticleSpec> lattice_pack(std::uint64_t seed, int nx, int ny, double a, double dmin, double dmax,
                                       double speed) {
  Rng rng(seed);
  std::vector<ParticleSpec> out;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      ParticleSpec p;
      p.x = (i + 0.5 * (j % 2)) * a;
      p.y = j * a * std::sqrt(3.0) / 2.0;
      p.d = rng.uniform(dmin, dmax);
      const double ang = rng.uniform(0.0, 2.0 * std::numbers::pi), v = speed * rng.uniform();
      p.vx = v * std::cos(ang);
      p.vy = v * std::sin(ang);
      out.push_back(p);
    }
  return out;
}

int run_cli(const std::string& args, std::string* out) {
  const std::string cmd = std::string(WETDEM_BINARY) + " " + args + " 2>&1";
  FILE* f = ::popen(cmd.c_str(), "r");
  if (!f) return -1;
  std::string s;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) s.append(buf.data(), n);
  const int st = ::pclose(f);
  if (out) *out = s;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string temp_dir(const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / ("wetdem_test_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string summary_without_timing(const std::string& json) {
  std::string out, line;
  std::istringstream in(json);
  bool in_timers = false;
  while (std::getline(in, line)) {
    if (in_timers) {
      if (line.find('}') != std::string::npos) in_timers = false;
      continue;
    }
    if (line.find("\"timers_seconds\"") != std::string::npos) {
      in_timers = line.find('}') == std::string::npos;
      continue;
    }
    if (line.find("\"wall_seconds\"") != std::string::npos || line.find("\"ns_per_") != std::string::npos ||
        line.find("\"threads\"") != std::string::npos)
      continue;
    out += line + "\n";
  }
  return out;
}

std::size_t Csv::col(const std::string& name) const {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return k;
  throw std::runtime_error("CSV has no column '" + name + "'");
}

Csv read_csv(const std::string& path) {
  Csv c;
  std::istringstream in(read_text(path));
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t a = 0;
    for (std::size_t k = 0; k <= line.size(); ++k)
      if (k == line.size() || line[k] == ',') {
        f.push_back(line.substr(a, k - a));
        a = k + 1;
      }
    if (first)
      c.header = f;
    else
      c.rows.push_back(f);
    first = false;
  }
  return c;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream o(path, std::ios::binary);
  o << text;
}

int spawn_sh(const std::string& cmd) {
  const std::string line = cmd.rfind("exec ", 0) == 0 ? cmd : "exec " + cmd;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return static_cast<int>(pid);
}

int wait_rc(int pid) {
  int st = 0;
  while (::waitpid(static_cast<pid_t>(pid), &st, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

bool wait_for_file(const std::string& path, int pid, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (std::filesystem::exists(path)) return true;
    int st = 0;
    if (pid > 0 && ::waitpid(static_cast<pid_t>(pid), &st, WNOHANG) == pid) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  return std::filesystem::exists(path);
}

std::vector<std::pair<std::string, std::string>> dir_contents(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::pair<std::string, std::string>> v;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && !e.is_symlink())
      v.emplace_back(fs::relative(e.path(), dir).string(), read_text(e.path().string()));
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace wetdem::test
