// The resume decision from a run directory (see run_state.hpp), and the small JSON reader
// it needs for summary.json (no JSON library in Debian's dev packages here).
#include "sweep/run_state.hpp"

#include <fmt/format.h>

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"

namespace wetdem::sweep {

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p, bool* ok) {
  std::ifstream in(p, std::ios::binary);
  *ok = static_cast<bool>(in);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Recursive-descent JSON reader; just enough for summary.json and the manifests.
class JsonFlat {
 public:
  JsonFlat(const std::string& s, std::map<std::string, std::string>& out) : s_(s), out_(out) {}
  void run() {
    value("");
    ws();
    if (i_ != s_.size()) fail("trailing characters");
  }

 private:
  [[noreturn]] void fail(const char* what) const {
    throw RuntimeError(fmt::format("malformed JSON at offset {}: {}", i_, what));
  }
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  char peek() {
    ws();
    if (i_ >= s_.size()) fail("unexpected end");
    return s_[i_];
  }
  void expect(char c) {
    if (peek() != c) fail("unexpected character");
    ++i_;
  }
  static std::string join(const std::string& prefix, const std::string& key) { return prefix.empty() ? key : prefix + "." + key; }
  std::string string() {
    expect('"');
    std::string o;
    while (true) {
      if (i_ >= s_.size()) fail("unterminated string");
      const char c = s_[i_++];
      if (c == '"') break;
      if (c != '\\') {
        o += c;
        continue;
      }
      if (i_ >= s_.size()) fail("unterminated escape");
      const char e = s_[i_++];
      switch (e) {
        case 'n': o += '\n'; break;
        case 't': o += '\t'; break;
        case 'r': o += '\r'; break;
        case 'b': o += '\b'; break;
        case 'f': o += '\f'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) fail("short \\u escape");
          const unsigned cp = static_cast<unsigned>(std::stoul(s_.substr(i_, 4), nullptr, 16));
          i_ += 4;
          if (cp < 0x80) o += static_cast<char>(cp);
          else if (cp < 0x800) o += static_cast<char>(0xC0 | (cp >> 6)), o += static_cast<char>(0x80 | (cp & 0x3F));
          else o += static_cast<char>(0xE0 | (cp >> 12)), o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
               o += static_cast<char>(0x80 | (cp & 0x3F));
          break;
        }
        default: o += e;
      }
    }
    return o;
  }
  void value(const std::string& path) {
    const char c = peek();
    if (c == '{') {
      ++i_;
      if (peek() == '}') {
        ++i_;
        return;
      }
      while (true) {
        const std::string k = string();
        expect(':');
        value(join(path, k));
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return;
      }
    }
    if (c == '[') {
      ++i_;
      if (peek() == ']') {
        ++i_;
        return;
      }
      for (std::size_t n = 0;; ++n) {
        value(join(path, std::to_string(n)));
        if (peek() == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return;
      }
    }
    if (c == '"') {
      out_[path] = string();
      return;
    }
    const std::size_t a = i_;
    while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '-' || s_[i_] == '+' || s_[i_] == '.')) ++i_;
    if (i_ == a) fail("expected a value");
    out_[path] = s_.substr(a, i_ - a);
  }

  const std::string& s_;
  std::map<std::string, std::string>& out_;
  std::size_t i_ = 0;
};

}  // namespace

const char* action_name(Action a) {
  switch (a) {
    case Action::skip: return "skip";
    case Action::resume: return "resume";
    case Action::fresh: return "start";
  }
  return "?";
}

std::map<std::string, std::string> flatten_json(const std::string& text) {
  std::map<std::string, std::string> out;
  JsonFlat(text, out).run();
  return out;
}

std::string summary_field(const std::string& dir, const std::string& key) {
  bool ok = false;
  const std::string text = slurp(fs::path(dir) / "summary.json", &ok);
  if (!ok) return "";
  try {
    const auto j = flatten_json(text);
    const auto it = j.find(key);
    return it == j.end() ? "" : it->second;
  } catch (const RuntimeError&) {
    return "";
  }
}

RunDirInfo inspect_run_dir(const std::string& dir, const std::string& expected_config) {
  RunDirInfo info;
  std::error_code ec;
  info.exists = fs::is_directory(dir, ec);
  if (!info.exists) return info;
  bool ok = false;
  const std::string cfg = slurp(fs::path(dir) / "sweep_config.toml", &ok);
  info.config_present = ok;
  info.config_matches = ok && cfg == expected_config;
  info.summary_status = summary_status(dir);
  if (info.summary_status == "failed") info.summary_failure = summary_field(dir, "failure");
  info.checkpoint = fs::is_regular_file(fs::path(dir) / "checkpoint.bin", ec);
  return info;
}

Decision decide(const RunDirInfo& info) {
  if (!info.exists) return {Action::fresh, "new"};
  if (!info.config_present) return {Action::fresh, "no sweep_config.toml: started clean"};
  if (!info.config_matches) return {Action::fresh, "its config differs from the sweep's: started clean"};
  if (info.summary_status == "complete") return {Action::skip, "finished"};
  if (info.summary_status == "failed" && info.summary_failure != "io")
    return {Action::skip, "failed a health check before (remove the directory to retry)"};
  const std::string was = info.summary_status == "failed" ? "an output could not be written" : info.summary_status;
  if (info.checkpoint) return {Action::resume, was.empty() ? "has a checkpoint" : was};
  return {Action::fresh, was.empty() ? "stopped before its first checkpoint: started clean" : was + ", no checkpoint: started clean"};
}

}  // namespace wetdem::sweep
