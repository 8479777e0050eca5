#pragma once
// What a sweep does with each run directory, decided from what is on disk, so that a
// stopped sweep (Ctrl-C, SIGTERM, a killed job, a dead node) resumes where it was:
//   - summary.json says "complete" (or "failed" on a numerical health check: that
//     deterministic failure would only repeat) and RUN/sweep_config.toml equals the
//     run's config                                                 -> skip;
//   - checkpoint.bin exists and the config matches                 -> `wetdem run --resume`;
//   - anything else (no directory, another config, a half-written first step) -> start
//     clean (the directory is emptied first).
// The decision is a pure function of a RunDirInfo so it is tested without processes.
#include <map>
#include <string>

namespace wetdem::sweep {

enum class Action { skip, resume, fresh };
const char* action_name(Action a);

struct RunDirInfo {
  bool exists = false;          ///< the directory exists
  bool config_present = false;  ///< RUN/sweep_config.toml exists
  bool config_matches = false;  ///< ... and equals the run's config text
  std::string summary_status;   ///< summary.json "status" ("" when absent or unreadable)
  std::string summary_failure;  ///< summary.json "failure" of a failed run: "health" or "io"
  bool checkpoint = false;      ///< checkpoint.bin exists
};

/// Look at a run directory (expected_config: the run's sweep_config.toml text).
RunDirInfo inspect_run_dir(const std::string& dir, const std::string& expected_config);

struct Decision {
  Action action = Action::fresh;
  std::string why;  ///< for the progress line: "finished", "config changed", ...
};
Decision decide(const RunDirInfo& info);

/// A JSON document flattened to "a.b.c" -> scalar text (numbers as written, strings
/// unescaped, true/false, null -> "null"; array elements as a.0, a.1, ...).
/// Throws RuntimeError on malformed JSON.
std::map<std::string, std::string> flatten_json(const std::string& text);

/// A top-level field of RUN/summary.json ("" when missing or unreadable).
std::string summary_field(const std::string& dir, const std::string& key);
inline std::string summary_status(const std::string& dir) {
  return summary_field(dir, "status");
}

}  // namespace wetdem::sweep
