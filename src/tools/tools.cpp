#include "tools/tools.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"

namespace wetdem::tools {

namespace {

/// The directory of the running binary (/proc/self/exe), "" when it cannot be read.
std::filesystem::path exe_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe.parent_path();
}

}  // namespace

std::vector<std::string> python_dir_candidates() {
  std::vector<std::string> c;
  if (const char* e = std::getenv("WETDEM_PYTHON_DIR")) c.emplace_back(e);
  // installed: <prefix>/bin/wetdem -> <prefix>/share/wetdem/python (cmake --install, the .deb)
  if (const auto d = exe_dir(); !d.empty())
    c.push_back((d.parent_path() / WETDEM_INSTALL_PYTHON_DIR).lexically_normal().string());
  // a build tree: the source tree it was built from (not with WETDEM_NO_SOURCE_TREE set:
  // scripts/ci_install.sh checks that an installed binary needs nothing from the source tree)
  if (!std::getenv("WETDEM_NO_SOURCE_TREE")) c.emplace_back(WETDEM_SOURCE_DIR "/python");
  return c;
}

std::string python_dir() {
  const auto c = python_dir_candidates();
  for (const auto& d : c)
    if (std::filesystem::exists(std::filesystem::path(d) / "plot_paper.py")) return d;
  return c.empty() ? std::string() : c.front();
}

namespace {

/// Run argv (argv[0] a path) and wait; the exit code, 127 when it cannot be started.
int spawn(std::vector<std::string> args, bool silent) {
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw RuntimeError("fork failed");
  if (pid == 0) {
    if (silent) {
      std::FILE* null = std::freopen("/dev/null", "w", stdout);
      null = std::freopen("/dev/null", "w", stderr);
      (void)null;
    }
    ::execv(av[0], av.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

/// The first executable `python3` on PATH ("" if none).
std::string python3_on_path() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string all = path;
  std::size_t a = 0;
  while (a <= all.size()) {
    const std::size_t b = std::min(all.find(':', a), all.size());
    const std::string d = all.substr(a, b - a);
    const std::string f = (d.empty() ? std::string(".") : d) + "/python3";
    if (::access(f.c_str(), X_OK) == 0) return f;
    a = b + 1;
  }
  return "";
}

}  // namespace

PythonChoice choose_python() {
  const std::string debian = "/usr/bin/python3";
  const std::string onpath = python3_on_path();
  std::error_code ec;
  const bool same =
      !onpath.empty() && std::filesystem::exists(debian) && std::filesystem::equivalent(onpath, debian, ec);
  if (!onpath.empty() && !same) {
    // the scripts need numpy and matplotlib, and pandas and tomllib for the readers (python/wetdem)
    if (spawn({onpath, "-c", "import numpy, matplotlib, pandas, tomllib"}, true) == 0)
      return {onpath, "the python3 on PATH (it has numpy, matplotlib and pandas)"};
    if (std::filesystem::exists(debian))
      return {debian, "Debian's: the python3 on PATH (" + onpath + ") lacks numpy, matplotlib or pandas"};
  }
  if (std::filesystem::exists(debian)) return {debian, same ? "the python3 on PATH (Debian's)" : "Debian's"};
  if (!onpath.empty()) return {onpath, "the python3 on PATH"};
  throw RuntimeError(
      "no python3 found (neither on PATH nor /usr/bin/python3): apt install python3-numpy python3-matplotlib "
      "python3-pandas");
}

int run_python(const std::string& script, const std::string& dir, const std::vector<std::string>& extra, const char*) {
  const std::string path = python_dir() + "/" + script;
  if (!std::filesystem::exists(path)) {
    std::string where;
    for (const auto& d : python_dir_candidates()) where += (where.empty() ? "" : ", ") + d;
    throw RuntimeError("cannot find the script '" + script + "' in " + where +
                       " (install wetdem with cmake --install, or set WETDEM_PYTHON_DIR)");
  }
  if (!std::filesystem::exists(dir)) throw InputError("directory '" + dir + "' does not exist");
  const PythonChoice py = choose_python();
  std::fprintf(stderr, "wetdem: running %s with %s, %s\n", script.c_str(), py.path.c_str(), py.why.c_str());
  std::vector<std::string> args = {py.path, path, dir};
  args.insert(args.end(), extra.begin(), extra.end());
  return spawn(args, false);
}

int print_script_help(const std::string& script) {
  const std::string path = python_dir() + "/" + script;
  std::fflush(stdout);
  if (!std::filesystem::exists(path)) {
    std::printf("\n(the options after DIR are those of %s, which is not installed here)\n", script.c_str());
    return 0;
  }
  std::printf("\nOptions after DIR go to the script %s unchanged (a \"--\" before them is allowed):\n\n",
              script.c_str());
  std::fflush(stdout);
  try {
    const PythonChoice py = choose_python();
    if (spawn({py.path, path, "--help"}, false) != 0)
      std::printf("(%s --help failed with %s: python3-numpy, python3-matplotlib and python3-pandas are needed)\n",
                  script.c_str(), py.path.c_str());
  } catch (const RuntimeError& e) {
    std::printf("(%s)\n", e.what());
  }
  return 0;
}

}  // namespace wetdem::tools
