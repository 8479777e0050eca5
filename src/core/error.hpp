#pragma once
// Errors that cross the library boundary. The CLI maps them onto exit codes:
// InputError -> 2 (bad config, bad file, bad command line: the user can fix it),
// RuntimeError -> 1 (the run itself failed: NaN, particle escaped, I/O failure).
// Messages name the key or line, the value, and what is allowed.
#include <stdexcept>
#include <string>

namespace wetdem {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

class RuntimeError : public std::runtime_error {
 public:
  explicit RuntimeError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace wetdem
