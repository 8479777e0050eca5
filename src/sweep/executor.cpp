// The local job pool of a sweep (see executor.hpp): fork/exec of `wetdem run`, polling
// waitpid every 50 ms, forwarding signals. Polling keeps the signal handling trivial and
// race-free; 50 ms is nothing next to runs of minutes.
#include "sweep/executor.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <thread>

#include "core/error.hpp"
#include "io/files.hpp"
#include "run/resume.hpp"

namespace wetdem::sweep {

namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_signal_count = 0;
extern "C" void on_pool_signal(int sig) {
  g_signal = sig;
  g_signal_count = g_signal_count + 1;
}

/// Install the pool's handlers (no SA_RESTART: sleeps wake up) and restore the old ones.
class SignalScope {
 public:
  SignalScope() {
    struct sigaction sa {};
    sa.sa_handler = on_pool_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0;
    for (int k = 0; k < 3; ++k) ::sigaction(kSigs[k], &sa, &old_[k]);
    g_signal = 0;
    g_signal_count = 0;
  }
  ~SignalScope() {
    for (int k = 0; k < 3; ++k) ::sigaction(kSigs[k], &old_[k], nullptr);
  }
  SignalScope(const SignalScope&) = delete;
  SignalScope& operator=(const SignalScope&) = delete;

 private:
  static constexpr int kSigs[3] = {SIGINT, SIGTERM, SIGHUP};
  struct sigaction old_[3]{};
};

struct Running {
  pid_t pid = -1;
  const Job* job = nullptr;
  Action action = Action::fresh;
  std::chrono::steady_clock::time_point t0;
};

pid_t spawn(const Job& job, Action action, const std::string& exe) {
  if (action == Action::fresh) {
    // a rerun removes the files of the earlier run (wetdem's own names, as --force does) and
    // the sweep's own (its config and log); a file the user put there stays
    std::error_code ec;
    if (fs::is_directory(job.dir, ec)) {
      run::clear_previous_run(job.dir);
      fs::remove(job.dir + "/run.log", ec);
    }
    io::make_dirs(job.dir);
    io::write_atomic(job.dir + "/sweep_config.toml", job.config_text);
  }
  const std::string log = job.dir + "/run.log";
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw RuntimeError(fmt::format("cannot open '{}': {}", log, std::strerror(errno)));
  Job j = job;
  j.action = action;
  std::vector<std::string> args = job_argv(j, exe);
  const std::string head = fmt::format("== wetdem sweep: {} {}\n", action_name(action), job.name);
  if (::write(fd, head.data(), head.size()) < 0) {
  }
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw RuntimeError(fmt::format("fork failed: {}", std::strerror(errno)));
  }
  if (pid == 0) {
    // child: die with the sweep (as a checkpointing SIGTERM), default signals, log as output
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(128 + SIGTERM);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::signal(SIGHUP, SIG_DFL);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execv(exe.c_str(), av.data());
    const std::string msg = fmt::format("wetdem sweep: cannot execute '{}': {}\n", exe, std::strerror(errno));
    if (::write(2, msg.data(), msg.size()) < 0) {
    }
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

int decode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
}

}  // namespace

std::vector<std::string> job_argv(const Job& job, const std::string& exe) {
  if (job.action == Action::resume) return {exe, "run", "--resume", job.dir, "-q"};
  return {exe, "run", job.dir + "/sweep_config.toml", "--out", job.dir, "-q"};
}

std::string self_exe(const char* argv0) {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && !p.empty()) return p.string();
  return fs::absolute(argv0 ? argv0 : "wetdem").string();
}

std::vector<JobResult> run_jobs(const std::vector<Job>& jobs, const PoolOptions& opt, int* signal_out) {
  SignalScope sigs;
  std::deque<std::pair<const Job*, Action>> queue;
  for (const auto& j : jobs)
    if (j.action != Action::skip) queue.emplace_back(&j, j.action);
  std::vector<Running> running;
  std::vector<JobResult> results;
  const int width = static_cast<int>(std::to_string(opt.total).size());
  std::size_t done = 0;
  const std::size_t todo = queue.size();
  int forwarded = 0;
  auto say = [&](const std::string& s) {
    if (!opt.quiet) std::fprintf(stderr, "%s%s\n", opt.label.c_str(), s.c_str());
  };

  while (!queue.empty() || !running.empty()) {
    // forward every new signal to the children; start nothing after one
    if (g_signal_count != forwarded) {
      forwarded = g_signal_count;
      if (forwarded == 1)
        say(fmt::format("signal {}: stopping the running runs (they write a checkpoint)", static_cast<int>(g_signal)));
      // the runner checkpoints on SIGINT/SIGTERM only: a SIGHUP (terminal closed) goes on as SIGTERM
      const int fwd = g_signal == SIGINT ? SIGINT : SIGTERM;
      for (const auto& r : running) ::kill(r.pid, fwd);
    }
    while (!g_signal && !queue.empty() && static_cast<int>(running.size()) < opt.jobs) {
      auto [job, action] = queue.front();
      queue.pop_front();
      Running r;
      r.job = job;
      r.action = action;
      r.t0 = std::chrono::steady_clock::now();
      r.pid = spawn(*job, action, opt.exe);
      running.push_back(r);
      say(fmt::format("[{:>{}}/{}] {:<6} {}{}", job->index + 1, width, opt.total, action_name(action), job->name,
                      job->why.empty() || action != job->action ? "" : " (" + job->why + ")"));
    }
    if (g_signal && !queue.empty()) queue.clear();

    bool reaped = false;
    for (std::size_t k = 0; k < running.size();) {
      int status = 0;
      const pid_t w = ::waitpid(running[k].pid, &status, WNOHANG);
      if (w == 0 || (w < 0 && errno == EINTR)) {
        ++k;
        continue;
      }
      reaped = true;
      const Running r = running[k];
      running.erase(running.begin() + static_cast<std::ptrdiff_t>(k));
      const int rc = w < 0 ? 1 : decode(status);
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - r.t0).count();
      const std::string st = summary_status(r.job->dir);
      if (r.action == Action::resume && (rc == 1 || rc == 2) && st != "complete" && st != "failed" && !g_signal) {
        // a checkpoint that cannot be continued (corrupt, from another version): start over
        say(fmt::format("{}: could not resume (exit {}; see {}/run.log): starting it clean", r.job->name, rc,
                        r.job->dir));
        queue.emplace_front(r.job, Action::fresh);
        continue;
      }
      ++done;
      JobResult res;
      res.index = r.job->index;
      res.exit_code = rc;
      res.status = st;
      res.seconds = secs;
      results.push_back(res);
      std::string verb, what;
      if (rc == 0 && st == "complete")
        verb = "done", what = fmt::format("complete in {:.1f} s", secs);
      else if (rc > 128 && rc < 160 && g_signal)
        verb = "stop",
        what = fmt::format("stopped by signal {} after {:.1f} s (a later sweep resumes it)", rc - 128, secs);
      else if (rc > 128 && rc < 160)
        verb = "FAIL", what = fmt::format(
                           "killed by signal {} after {:.1f} s (out of memory?); a later sweep resumes it from its "
                           "last checkpoint, if any",
                           rc - 128, secs);
      else
        verb = "FAIL",
        what = fmt::format("failed (exit {}, status '{}'; see {}/run.log)", rc, st.empty() ? "none" : st, r.job->dir);
      say(fmt::format("[{:>{}}/{}] {:<6} {} {}  ({}/{} of this {})", r.job->index + 1, width, opt.total, verb,
                      r.job->name, what, done, todo, opt.label.empty() ? "sweep" : "rank"));
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  *signal_out = static_cast<int>(g_signal);
  return results;
}

}  // namespace wetdem::sweep
