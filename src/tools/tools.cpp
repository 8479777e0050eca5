#include "tools/tools.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "core/error.hpp"

namespace wetdem::tools {

std::string python_dir() {
  if (const char* e = std::getenv("WETDEM_PYTHON_DIR")) return e;
  return WETDEM_SOURCE_DIR "/python";
}

int run_python(const std::string& script, const std::string& dir, const std::vector<std::string>& extra, const char*) {
  const std::string path = python_dir() + "/" + script;
  if (!std::filesystem::exists(path)) throw RuntimeError("cannot find the script '" + path + "' (set WETDEM_PYTHON_DIR)");
  if (!std::filesystem::exists(dir)) throw InputError("directory '" + dir + "' does not exist");
  const char* py = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::vector<std::string> args = {py, path, dir};
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> av;
  for (auto& a : args) av.push_back(a.data());
  av.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw RuntimeError("fork failed");
  if (pid == 0) {
    ::execvp(py, av.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

}  // namespace wetdem::tools
