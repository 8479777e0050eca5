// libFuzzer target: the TOML config parser, --set overrides and resolve().
//
// Why: the config is the one input every user writes by hand. Whatever the bytes, the
// parser must either accept them or throw an InputError with a message; any other
// exception, a crash, a leak or undefined behaviour is a bug. On top of that, a config
// that is accepted must survive the round trip a checkpoint makes (render -> parse ->
// resolve, the way `wetdem run --resume` rebuilds a run): otherwise a run could be
// started but never resumed.
//
// The input is used twice: as a TOML file, and line by line as `--set key=value`.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/config.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_config.hpp"

namespace {

/// The value lines of a rendered config (comments carry origins, which differ).
std::string values_only(const std::string& rendered) {
  std::string out;
  std::size_t pos = 0;
  while (pos < rendered.size()) {
    std::size_t e = rendered.find('\n', pos);
    if (e == std::string::npos) e = rendered.size();
    if (rendered[pos] != '#') out.append(rendered, pos, e - pos + 1);
    pos = e + 1;
  }
  return out;
}

void round_trip(const wetdem::config::Tree& tree) {
  const wetdem::SimConfig c = wetdem::resolve(tree);
  const std::string text = wetdem::config::render(tree, wetdem::resolved_extras(c));
  wetdem::config::Tree again = wetdem::config_tree();
  try {
    wetdem::config::parse_toml(text, "checkpoint (config)", again);
    const wetdem::SimConfig c2 = wetdem::resolve(again);
    if (values_only(wetdem::config::render(again, wetdem::resolved_extras(c2))) != values_only(text)) __builtin_trap();
  } catch (const wetdem::InputError&) {
    __builtin_trap();  // an accepted config whose rendering is refused: resume would fail
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    wetdem::config::Tree tree = wetdem::config_tree();
    wetdem::config::parse_toml(text, "fuzz.toml", tree);
    round_trip(tree);
  } catch (const wetdem::InputError&) {
  }
  try {
    wetdem::config::Tree tree = wetdem::config_tree();
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t e = text.find('\n', pos);
      if (e == std::string::npos) e = text.size();
      wetdem::config::apply_override(text.substr(pos, e - pos), tree);
      pos = e + 1;
    }
    round_trip(tree);
  } catch (const wetdem::InputError&) {
  }
  return 0;
}
