#include "run/resume.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <sstream>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"
#include "io/files.hpp"
#include "run/summary.hpp"
#include "scenario/scenario.hpp"

namespace wetdem::run {

namespace fs = std::filesystem;

StartDecision decide_start(const config::Tree& given, const std::string& out, bool resume, bool changing) {
  StartDecision d;
  d.tree = config::Tree(given.keys());  // a checkpoint's config is read over the same keys
  if (!resume) {
    d.tree = given;
    return d;
  }
  std::error_code ec;
  if (!fs::is_directory(out, ec))
    throw InputError(
        fmt::format("--resume '{}': no such run directory (give the --out directory of the run to continue)", out));
  // Resuming a finished run changes nothing: its outputs are final.
  const std::string status = summary_field(out, "status");
  if (!changing && status == "complete" && io::file_exists(out + "/timeseries.csv") &&
      !io::file_exists(out + "/timeseries.csv.partial")) {
    d.nothing_to_do = true;
    return d;
  }
  if (status == "failed" && summary_field(out, "failure") == "health")
    throw InputError(
        fmt::format("--resume '{}': this run stopped on a failed numerical health check (see \"message\" in "
                    "{}/summary.json); resuming would repeat the failure: start a new run with the change "
                    "that message suggests",
                    out, out));
  const std::string ck = checkpoint_path(out);
  std::error_code ec2;
  if (!fs::exists(ck, ec2) && !fs::exists(previous_checkpoint_path(out), ec2)) {
    const RunMark m = read_run_mark(out);
    const std::string cfg = out + "/config.toml";
    if (m.valid && fs::is_regular_file(cfg, ec2) && summary_field(out, "status").empty()) {
      d.config_file_text = io::read_file(cfg);
      if (text_hash(d.config_file_text) == m.config_hash) {
        d.from_start = true;
        d.run_id = m.run_id;
        config::parse_toml(d.config_file_text, cfg, d.tree);
        return d;
      }
    }
  }
  d.rs = read_newest_checkpoint_header(out, "resuming", d.checkpoint);
  config::parse_toml(d.rs.config_text, d.checkpoint + " (config)", d.tree);
  return d;
}

// ---------------------------------------------------------------- wetdem's own files

namespace {

bool ends_with(const std::string& s, const char* suf) {
  const std::size_t n = std::strlen(suf);
  return s.size() >= n && s.compare(s.size() - n, n, suf) == 0;
}

}  // namespace

bool is_run_file(const std::string& n) {
  static const char* const names[] = {"checkpoint.bin",
                                      "checkpoint.prev.bin",
                                      "checkpoint.new.bin",
                                      "summary.json",
                                      "final_state.csv",
                                      "config.toml",
                                      "particles.pvd",
                                      "contacts.pvd",
                                      "trajectory.h5",
                                      "timeseries.csv",
                                      "cycles.csv",
                                      "alpha_bins.csv",
                                      "timeseries.csv.partial",
                                      "cycles.csv.partial",
                                      "alpha_bins.csv.partial",
                                      "events.csv",
                                      "events.csv.partial",
                                      "profiles.csv",
                                      "profiles.csv.partial",
                                      "profiles_alpha.csv",
                                      "profiles_alpha.csv.partial",
                                      "maps.pvd",
                                      kRunMark};
  for (const char* k : names)
    if (n == k) return true;
  return false;
}

bool is_snapshot_file(const std::string& n) {
  const bool vtp =
      (n.rfind("particles_", 0) == 0 && ends_with(n, ".vtp")) ||
      (n.rfind("contacts_", 0) == 0 && (ends_with(n, ".vtp") || ends_with(n, ".csv") || ends_with(n, ".dump")));
  return vtp || n == "index.csv" || n == "index.csv.partial" || n == "dump.lammpstrj" || n == "dump.lammpstrj.partial";
}

bool is_map_file(const std::string& n) {
  // maps/cycle_NNNNNN.vti, maps/window_NNNNNN.vti (profiles.map)
  for (const char* pre : {"cycle_", "window_"}) {
    const std::string p = pre;
    if (n.size() == p.size() + 10 && n.rfind(p, 0) == 0 && ends_with(n, ".vti") &&
        std::all_of(n.begin() + static_cast<std::ptrdiff_t>(p.size()), n.end() - 4,
                    [](char c) { return c >= '0' && c <= '9'; }))
      return true;
  }
  return false;
}

std::uint64_t text_hash(const std::string& s) {
  Fnv1a h;
  h.add_string(s);
  return h.value();
}

RunMark read_run_mark(const std::string& out) {
  RunMark m;
  const std::string path = out + "/" + kRunMark;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return m;
  m.present = true;
  std::istringstream in(io::read_file(path));
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("run_id = ", 0) == 0) m.run_id = line.substr(9);
    if (line.rfind("config_fnv1a = ", 0) == 0) m.config_hash = std::strtoull(line.c_str() + 15, nullptr, 16);
    if (line.rfind("previous_config_fnv1a = ", 0) == 0)
      m.previous_config_hash = std::strtoull(line.c_str() + 24, nullptr, 16);
  }
  m.valid = m.run_id.size() == 32 && m.config_hash != 0;
  return m;
}

std::string new_run_id() {
  std::random_device rd;
  std::uint64_t a = (static_cast<std::uint64_t>(rd()) << 32) ^ rd(),
                b = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  a ^= static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  b ^= static_cast<std::uint64_t>(::getpid()) << 17;
  return fmt::format("{:016x}{:016x}", a, b);
}

void write_run_mark(const std::string& out, const std::string& run_id, const std::string& config_text,
                    std::uint64_t previous_config_hash) {
  std::string text = fmt::format(
      "# written by wetdem {}: this directory holds a wetdem run; wetdem replaces or removes only\n"
      "# its own files here (never one it did not write). Do not edit.\n"
      "run_id = {}\nconfig_fnv1a = {:016x}\n",
      WETDEM_VERSION, run_id, text_hash(config_text));
  if (previous_config_hash != 0) text += fmt::format("previous_config_fnv1a = {:016x}\n", previous_config_hash);
  io::write_atomic(out + "/" + kRunMark, text);
}

void check_fresh_dir(const std::string& out, bool force) {
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return;  // a new directory: nothing to protect
  std::vector<std::string> ours;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (is_run_file(it->path().filename().string())) ours.push_back(it->path().filename().string());
  for (const auto& [sub, is_ours] : {std::pair{"snapshots", &is_snapshot_file}, std::pair{"maps", &is_map_file}}) {
    const std::string dir = out + "/" + sub;
    if (fs::is_directory(dir, ec))
      for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (is_ours(it->path().filename().string()))
          ours.push_back(std::string(sub) + "/" + it->path().filename().string());
  }
  std::sort(ours.begin(), ours.end());
  const RunMark m = read_run_mark(out);
  if (!m.valid) {
    if (ours.empty()) return;
    // config.toml first: the commonest case is `wetdem run config.toml --out .`
    const std::string name =
        std::find(ours.begin(), ours.end(), "config.toml") != ours.end() ? "config.toml" : ours.front();
    throw InputError(
        fmt::format("--out '{}': '{}/{}' exists and was not written by wetdem ({}/{} {}, which marks the "
                    "files of a wetdem run); a fresh run would overwrite it: move it away or choose another --out",
                    out, out, name, out, kRunMark, m.present ? "is damaged" : "is missing"));
  }
  const std::string cfg = out + "/config.toml";
  const auto h = fs::exists(cfg, ec) ? text_hash(io::read_file(cfg)) : m.config_hash;
  if (h != m.config_hash && (m.previous_config_hash == 0 || h != m.previous_config_hash))
    throw InputError(
        fmt::format("--out '{}': '{}' is not the config wetdem wrote there (it was edited or replaced); a fresh "
                    "run would overwrite it: move it away or choose another --out",
                    out, cfg));
  if (!force && summary_field(out, "status") == "complete")
    throw InputError(
        fmt::format("--out '{}' holds a complete earlier run (summary.json: \"status\": \"complete\"); a fresh run "
                    "would delete it: choose another --out, or give --force to replace it (only the files wetdem "
                    "wrote there are removed)",
                    out));
}

void check_resume_binding(const std::string& out, const RunnerState& rs) {
  const RunMark m = read_run_mark(out);
  if (!m.valid)
    throw InputError(
        fmt::format("--resume '{}': {}/{} {}: this is not the directory of a wetdem run, or its mark was deleted; "
                    "refusing to resume into it",
                    out, out, kRunMark, m.present ? "is damaged" : "is missing"));
  if (m.run_id != rs.run_id)
    throw InputError(
        fmt::format("--resume '{}': {} belongs to another run (run id {}) than this directory (run id {}, in {}/{}): "
                    "it was copied here from another run; refusing to mix two runs",
                    out, checkpoint_path(out), rs.run_id, m.run_id, out, kRunMark));
  // an extension changes the run's config: until its new checkpoint is written the old one
  // (the mark's previous config) is still the run's
  const auto ours = [&](std::uint64_t h) {
    return h == m.config_hash || (m.previous_config_hash != 0 && h == m.previous_config_hash);
  };
  if (!ours(text_hash(rs.config_text)))
    throw InputError(
        fmt::format("--resume '{}': the checkpoint's config is not the one this directory's run started with "
                    "({}/{}); refusing to mix two runs",
                    out, out, kRunMark));
  const std::string cfg = out + "/config.toml";
  std::error_code ec;
  std::string cfg_text;
  if (fs::exists(cfg, ec) && (cfg_text = io::read_file(cfg)) != rs.config_text && !ours(text_hash(cfg_text)))
    throw InputError(
        fmt::format("--resume '{}': '{}' differs from the config the run started with (kept in its checkpoint): "
                    "it was edited, but a run continues with the config it started with; move the edited file "
                    "away (the resume writes the run's config again) or start a new run with it",
                    out, cfg));
}

// ---------------------------------------------------------------- the run lock

RunLock::RunLock(const std::string& out) {
  // a POSIX record lock (fcntl): released by the kernel when the holder dies, and F_GETLK
  // names the holder's pid without writing anything into the file
  const std::string path = out + "/" + kRunLock;
  out_ = out;
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  created_ = fd_ >= 0;
  if (!created_) fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(fmt::format("cannot create the lock file '{}': {}", path, std::strerror(errno)));
  struct flock fl {};
  fl.l_type = F_WRLCK;
  fl.l_whence = SEEK_SET;
  if (::fcntl(fd_, F_SETLK, &fl) != 0) {
    struct flock q {};
    q.l_type = F_WRLCK;
    q.l_whence = SEEK_SET;
    const bool known = ::fcntl(fd_, F_GETLK, &q) == 0 && q.l_type != F_UNLCK;
    ::close(fd_);
    fd_ = -1;
    throw InputError(
        fmt::format("'{}' is in use by another wetdem (pid {}, holding a lock on {}): wait for it to end or stop "
                    "it, or choose another --out",
                    out, known ? std::to_string(q.l_pid) : std::string("?"), path));
  }
}

long run_lock_holder(const std::string& out) {
  const std::string path = out + "/" + kRunLock;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  struct flock q {};
  q.l_type = F_WRLCK;
  q.l_whence = SEEK_SET;
  const bool held = ::fcntl(fd, F_GETLK, &q) == 0 && q.l_type != F_UNLCK;
  ::close(fd);
  return held ? static_cast<long>(q.l_pid) : 0;
}

RunLock::~RunLock() {
  if (fd_ < 0) return;
  // a refused start in a directory that holds no run (a --resume of the wrong directory)
  // leaves nothing of wetdem's there: the lock file it made goes (still held: no one else
  // can be running there)
  std::error_code ec;
  if (created_ && !fs::exists(out_ + "/" + kRunMark, ec)) ::unlink((out_ + "/" + kRunLock).c_str());
  ::close(fd_);
}

// ---------------------------------------------------------------- directories

void make_out_dirs(const std::string& out, bool snapshots_on) {
  std::error_code ec;
  // OUT/snapshots as a link to another directory (a user's): never written or cleared through
  for (const char* sub : {"snapshots", "maps"}) {
    const std::string snap = out + "/" + sub;
    if (fs::is_symlink(snap, ec))
      throw InputError(
          fmt::format("--out '{}': '{}' is a symbolic link (to '{}'), not a directory of this run; wetdem never "
                      "writes or removes files through a linked directory: remove the link (or make it a real "
                      "directory) or choose another --out",
                      out, snap, fs::read_symlink(snap, ec).string()));
  }
  const bool existed = fs::exists(out, ec);
  io::make_dirs(out);
  if (!snapshots_on) return;
  try {
    io::make_dirs(out + "/snapshots");
  } catch (const InputError&) {
    if (!existed) fs::remove_all(out, ec);
    throw;
  }
}

void clear_previous_run(const std::string& out) {
  std::error_code ec;
  std::vector<fs::path> old;
  for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
    if (is_run_file(it->path().filename().string()) && it->path().filename() != kRunMark) old.push_back(it->path());
  io::remove_stale_temporaries(out, is_run_file);
  for (const auto& [sub, is_ours] : {std::pair{"snapshots", &is_snapshot_file}, std::pair{"maps", &is_map_file}}) {
    const std::string dir = out + "/" + sub;
    if (fs::is_directory(dir, ec) && !fs::is_symlink(dir, ec)) {  // never through a linked directory
      for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
        if (is_ours(it->path().filename().string())) old.push_back(it->path());
      io::remove_stale_temporaries(dir, is_ours);
    }
  }
  for (const auto& p : old) fs::remove(p, ec);
}

void remove_stale_files(const std::string& out, bool snapshots_on) {
  io::remove_stale_temporaries(out, is_run_file);
  if (snapshots_on) io::remove_stale_temporaries(out + "/snapshots", is_snapshot_file);
  std::error_code ec;
  if (fs::is_directory(out + "/maps", ec) && !fs::is_symlink(out + "/maps", ec))
    io::remove_stale_temporaries(out + "/maps", is_map_file);
}

}  // namespace wetdem::run

namespace wetdem::run {

std::vector<std::string> resume_keys() {
  // the end conditions of every registered scenario, then the common keys
  std::vector<std::string> v;
  for (const ScenarioType& t : scenario_types()) v.insert(v.end(), t.resume_keys.begin(), t.resume_keys.end());
  for (const char* c : {"time.t_end", "checkpoint.every", "output.progress"}) v.emplace_back(c);
  return v;
}

std::vector<std::string> from_fixed_keys() {
  // the common keys, then those that make each registered scenario's particles
  std::vector<std::string> v = {"scenario.type", "material.mass_scaling"};
  for (const ScenarioType& t : scenario_types()) v.insert(v.end(), t.from_fixed_keys.begin(), t.from_fixed_keys.end());
  return v;
}

namespace {
std::string set_key(const std::string& s) {
  std::string key = s.substr(0, s.find('='));
  while (!key.empty() && (key.back() == ' ' || key.back() == '\t')) key.pop_back();
  while (!key.empty() && (key.front() == ' ' || key.front() == '\t')) key.erase(key.begin());
  return key;
}
}  // namespace

void check_resume_sets(const std::vector<std::string>& sets) {
  const auto& ok = resume_keys();
  for (const std::string& s : sets) {
    const std::string key = set_key(s);
    if (std::find(ok.begin(), ok.end(), key) == ok.end()) {
      std::string list;
      for (const auto& k : ok) list += (list.empty() ? "" : ", ") + k;
      throw InputError(
          fmt::format("--resume --set {}: {} cannot change when a run continues (it would change the run up to its "
                      "old end, or the particles); --resume may change only: {} (docs/extend.md). For another "
                      "change start a new run from this one's last state: wetdem run CONFIG --from DIR --out NEW",
                      s, key.empty() ? "(no key)" : key, list));
    }
  }
}

std::vector<std::string> apply_resume_sets(config::Tree& t, const std::vector<std::string>& sets) {
  check_resume_sets(sets);
  std::vector<std::string> changes;
  std::vector<std::pair<std::string, std::string>> keys;  // key, value before
  for (const std::string& s : sets) {
    const std::string key = set_key(s);
    if (std::none_of(keys.begin(), keys.end(), [&](const auto& kv) { return kv.first == key; }))
      keys.emplace_back(key, config::value_to_string(t.get(key)));
    config::apply_override(s, t);
  }
  for (const auto& [key, before] : keys) {
    const std::string after = config::value_to_string(t.get(key));
    if (before != after) changes.push_back(fmt::format("{}: {} -> {}", key, before, after));
  }
  return changes;
}

RunnerState read_newest_checkpoint_header(const std::string& out, const char* doing, std::string& path) {
  path = checkpoint_path(out);
  try {
    return read_checkpoint_header(path);
  } catch (const InputError& e) {
    // the older of the two alternating checkpoints, where the newest is damaged or missing
    const std::string prev = previous_checkpoint_path(out);
    std::error_code ec;
    if (!fs::exists(prev, ec)) throw;
    RunnerState rs;
    try {
      rs = read_checkpoint_header(prev);
    } catch (const InputError&) {
      throw e;
    }
    path = prev;
    std::fprintf(stderr, "wetdem: warning: %s; %s from the older checkpoint '%s' instead\n", e.what(), doing,
                 prev.c_str());
    return rs;
  }
}

}  // namespace wetdem::run
