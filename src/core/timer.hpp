#pragma once
// Per-stage wall-clock timers. The step pipeline names its stages; the names
// double as timer keys in summary.json and in the benchmark line.
#include <array>
#include <chrono>
#include <cstddef>

namespace wetdem {

enum class Stage : std::size_t { protocol, kick_drift, neighbor, force, kick, ledger, diagnostics, output, count };

inline const char* stage_name(Stage s) {
  switch (s) {
    case Stage::protocol:
      return "protocol";
    case Stage::kick_drift:
      return "kick_drift";
    case Stage::neighbor:
      return "neighbor";
    case Stage::force:
      return "force";
    case Stage::kick:
      return "kick";
    case Stage::ledger:
      return "ledger";
    case Stage::diagnostics:
      return "diagnostics";
    case Stage::output:
      return "output";
    default:
      return "?";
  }
}

class StageTimers {
 public:
  using clock = std::chrono::steady_clock;
  void start(Stage s) {
    current_ = s;
    t0_ = clock::now();
  }
  void stop() { acc_[static_cast<std::size_t>(current_)] += std::chrono::duration<double>(clock::now() - t0_).count(); }
  double seconds(Stage s) const { return acc_[static_cast<std::size_t>(s)]; }
  void reset() { acc_.fill(0.0); }
  void set_enabled(bool on) { enabled_ = on; }
  bool enabled() const { return enabled_; }

 private:
  std::array<double, static_cast<std::size_t>(Stage::count)> acc_{};
  Stage current_ = Stage::protocol;
  clock::time_point t0_{};
  bool enabled_ = true;
};

/// RAII scope for one stage; costs two clock reads when enabled.
class StageScope {
 public:
  StageScope(StageTimers& t, Stage s) : t_(t.enabled() ? &t : nullptr) {
    if (t_) t_->start(s);
  }
  ~StageScope() {
    if (t_) t_->stop();
  }
  StageScope(const StageScope&) = delete;
  StageScope& operator=(const StageScope&) = delete;

 private:
  StageTimers* t_;
};

}  // namespace wetdem
