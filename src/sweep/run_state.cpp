// The resume decision from a run directory (see run_state.hpp), and the reading of
// summary.json (nlohmann-json).
#include "sweep/run_state.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <vector>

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

/// nlohmann-json's parser with a SAX handler that flattens the document to "a.b.0.c" ->
/// scalar text, keeping each floating-point number's digits as written (sweep.csv copies
/// them verbatim).
class FlattenSax : public nlohmann::json_sax<nlohmann::json> {
 public:
  explicit FlattenSax(std::map<std::string, std::string>& out) : out_(out) {}
  bool null() override { return put("null"); }
  bool boolean(bool v) override { return put(v ? "true" : "false"); }
  bool number_integer(number_integer_t v) override { return put(std::to_string(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(std::to_string(v)); }
  bool number_float(number_float_t, const string_t& text) override { return put(text); }
  bool string(string_t& v) override { return put(v); }
  bool binary(binary_t&) override { return false; }
  bool start_object(std::size_t) override { return open(true); }
  bool key(string_t& k) override {
    stack_.back().key = k;
    return true;
  }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(false); }
  bool end_array() override { return close(); }
  bool parse_error(std::size_t position, const std::string&, const nlohmann::detail::exception& ex) override {
    throw RuntimeError(fmt::format("malformed JSON at offset {}: {}", position, ex.what()));
  }

 private:
  struct Level {
    bool object;
    std::string key;
    std::size_t index;
    std::string path;  ///< of the container itself
  };
  /// The path of the value that comes next (and advance an array's index).
  std::string next_path() {
    if (stack_.empty()) return "";
    Level& l = stack_.back();
    const std::string name = l.object ? l.key : std::to_string(l.index++);
    return l.path.empty() ? name : l.path + "." + name;
  }
  bool put(std::string v) {
    out_[next_path()] = std::move(v);
    return true;
  }
  bool open(bool object) {
    const std::string p = next_path();
    stack_.push_back({object, "", 0, p});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }
  std::map<std::string, std::string>& out_;
  std::vector<Level> stack_;
};

}  // namespace

const char* action_name(Action a) {
  switch (a) {
    case Action::skip:
      return "skip";
    case Action::resume:
      return "resume";
    case Action::fresh:
      return "start";
  }
  return "?";
}

std::map<std::string, std::string> flatten_json(const std::string& text) {
  std::map<std::string, std::string> out;
  FlattenSax sax(out);
  nlohmann::json::sax_parse(text, &sax);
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
  return {Action::fresh,
          was.empty() ? "stopped before its first checkpoint: started clean" : was + ", no checkpoint: started clean"};
}

}  // namespace wetdem::sweep
