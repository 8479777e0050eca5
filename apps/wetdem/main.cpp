// The `wetdem` command: a thin layer over the library. It parses the command line,
// builds the config tree (file, then --set overrides), and hands over to the runner.
// Exit codes: 0 success, 1 runtime failure, 2 bad input (config, files, command line).
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "io/config.hpp"
#include "run/output_schemas.hpp"
#include "run/runner.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_config.hpp"
#include "sweep/sweep.hpp"
#include "tools/tools.hpp"
#include "wetdem_version.hpp"

namespace {

wetdem::config::Tree make_tree(const std::string& file, const std::vector<std::string>& sets) {
  wetdem::config::Tree t = wetdem::config_tree();
  if (!file.empty()) wetdem::config::parse_file(file, t);
  for (const auto& s : sets) wetdem::config::apply_override(s, t);
  // record particles.file and shear_cell.packing as absolute paths so OUT/config.toml is self-contained
  for (const char* key : {"particles.file", "shear_cell.packing"}) {
    if (!t.is_set(key)) continue;
    std::string f = t.get_string(key);
    if (!f.empty() && f[0] != '/') {
      const std::string base = t.origin(key).rfind("--set", 0) == 0 ? "." : t.base_dir;
      f = std::filesystem::absolute(std::filesystem::path(base) / f).lexically_normal().string();
      t.set(key, f, t.origin(key));
    }
  }
  return t;
}

/// --set KEY=VALUE: exactly one assignment per occurrence, repeatable, so that a
/// positional file after it stays the file (`wetdem config --set time.dt=0.01 FILE`).
void add_set_option(CLI::App* cmd, std::vector<std::string>& sets, const std::string& what) {
  cmd->add_option("--set", sets, what)->allow_extra_args(false)->type_name("KEY=VALUE");
}

/// What the command line gave, for every subcommand.
struct Args {
  std::string cfg_file, out_dir = "out", resume_dir, from_dir, sweep_file, dir;
  std::vector<std::string> sets;
  int threads = 1, jobs = 1;
  bool quiet = false, force = false, markdown = false;
};

/// The subcommands and the options whose presence (not only value) matters.
struct Cli {
  CLI::App *run, *cfg, *sweep, *outputs, *plot, *render;
  CLI::Option *out_opt, *resume_opt, *from_opt;
};

Cli define_cli(CLI::App& app, Args& a) {
  Cli c{};
  c.run = app.add_subcommand("run", "run a simulation (no CONFIG: the built-in default, a shortened wet shear cell)");
  c.run->add_option("config", a.cfg_file, "config file (TOML)");
  add_set_option(c.run, a.sets, "override a key: --set section.key=value (repeatable)");
  c.out_opt = c.run->add_option("--out", a.out_dir, "output directory")->capture_default_str();
  c.run->add_option("--threads", a.threads, "OpenMP threads (results are identical for any number)")
      ->check(CLI::Range(1, 1024));
  c.run->add_flag("--quiet,-q", a.quiet, "no progress lines");
  c.resume_opt =
      c.run->add_option("--resume", a.resume_dir,
                        "continue the run in DIR from its last checkpoint (with --set: changed end conditions, "
                        "which may extend a finished run; docs/extend.md)");
  c.from_opt =
      c.run->add_option("--from", a.from_dir,
                        "start a new run (CONFIG, --out NEW) from the last state of the run in DIR: particles, "
                        "springs and bridges (docs/extend.md)");
  c.run->add_flag(
      "--force,--overwrite", a.force,
      "start afresh in an --out that holds a complete earlier run (replaces only the files wetdem wrote there)");

  c.cfg = app.add_subcommand("config", "print the fully resolved config, every default included, with comments");
  c.cfg->add_option("config", a.cfg_file, "config file (TOML)");
  c.cfg->add_flag("--markdown", a.markdown, "print the reference of every key as a Markdown table (docs/config.md)");
  add_set_option(c.cfg, a.sets, "override a key (repeatable)");

  c.sweep = app.add_subcommand("sweep", "run a grid of configs (base config × lists of overrides × seeds)");
  c.sweep->add_option("sweep", a.sweep_file, "sweep file (TOML)")->required();
  c.sweep->add_option("--jobs", a.jobs, "runs at a time on this machine")->check(CLI::Range(1, 1024));
  c.sweep->add_option("--out", a.out_dir, "sweep output directory")->capture_default_str();
  c.sweep->add_flag("--quiet,-q", a.quiet, "no progress lines");
  add_set_option(c.sweep, a.sets, "override a key in every run, like a line of the sweep file's [set] (repeatable)");

  // hidden: the column tables of docs/outputs.md (scripts/gen_outputs_doc.sh)
  c.outputs = app.add_subcommand("outputs", "")->group("");
  c.outputs->add_flag("--markdown", a.markdown, "print the column tables of docs/outputs.md");

  c.plot = app.add_subcommand(
      "plot", "draw the paper's figures (PNG, PDF) from a run or sweep directory (options: wetdem plot --help)");
  c.plot->add_option("dir", a.dir, "run or sweep output directory")->required();
  c.render = app.add_subcommand(
      "render", "draw pictures of the pack (PNG) and a movie of a cycle (MP4) (options: wetdem render --help)");
  c.render->add_option("dir", a.dir, "run output directory with snapshots")->required();
  // everything after DIR goes to the script unchanged (options included, in order)
  c.plot->prefix_command();
  c.render->prefix_command();
  return c;
}

/// `wetdem run --resume DIR`: the checks of what may come with it, then the resumed run.
int resume_command(const Args& a, const Cli& c, wetdem::RunOptions opt) {
  // --resume given (even as "", an unset shell variable) means resume: never a fresh run
  if (a.resume_dir.empty())
    throw wetdem::InputError(
        "--resume: the directory is empty (an unset shell variable?); give the --out directory of "
        "the run to continue");
  if (a.force) throw wetdem::InputError("--force is for a fresh run; --resume continues the run in its directory");
  if (!a.cfg_file.empty())
    throw wetdem::InputError(
        "--resume takes the config from the checkpoint: give no CONFIG with it (--set may change "
        "its end conditions, docs/extend.md; for other changes: wetdem run CONFIG --from DIR --out NEW)");
  if (c.from_opt->count() > 0)
    throw wetdem::InputError("--from starts a new run; --resume continues the run in its directory");
  if (c.out_opt->count() > 0) {
    std::error_code ec;
    if (!std::filesystem::equivalent(a.out_dir, a.resume_dir, ec))
      throw wetdem::InputError(
          fmt::format("--resume '{}' --out '{}': a resumed run continues in its own directory and "
                      "writes nowhere else; give no --out (to start a new run from its state in "
                      "another directory: --from {} --out {})",
                      a.resume_dir, a.out_dir, a.resume_dir, a.out_dir));
  }
  opt.resume = true;
  opt.resume_sets = a.sets;
  opt.out_dir = a.resume_dir;
  return wetdem::run_simulation(wetdem::config_tree(), opt);
}

/// `wetdem run`: a fresh run, a run --from another, or a resumed one.
int run_command(const Args& a, const Cli& c) {
  wetdem::RunOptions opt;
  opt.threads = a.threads;
  opt.quiet = a.quiet;
  opt.force = a.force;
  if (c.resume_opt->count() > 0) return resume_command(a, c, opt);
  if (c.from_opt->count() > 0) {
    if (a.from_dir.empty())
      throw wetdem::InputError(
          "--from: the directory is empty (an unset shell variable?); give the --out directory of the "
          "run whose last state the new run starts from");
    if (c.out_opt->count() == 0)
      throw wetdem::InputError("--from DIR needs --out NEW: the new run's own directory (it never writes into DIR)");
    opt.from_dir = a.from_dir;
    opt.config_file_given = !a.cfg_file.empty();
  }
  opt.out_dir = a.out_dir;
  opt.builtin_default = a.cfg_file.empty() && a.sets.empty() && c.from_opt->count() == 0;
  return wetdem::run_simulation(make_tree(a.cfg_file, a.sets), opt);
}

/// The parsed subcommand, run.
int dispatch(const Args& a, const Cli& c, const char* argv0) {
  if (c.run->parsed()) return run_command(a, c);
  if (c.cfg->parsed() && a.markdown) {
    std::fputs(wetdem::config::reference_markdown(*wetdem::config_registry()).c_str(), stdout);
    return 0;
  }
  if (c.cfg->parsed()) {
    const auto tree = make_tree(a.cfg_file, a.sets);
    const auto resolved = wetdem::resolve(tree);
    std::fputs(wetdem::config::render(tree, wetdem::resolved_extras(resolved)).c_str(), stdout);
    return 0;
  }
  if (c.sweep->parsed()) return wetdem::sweep::run_sweep(a.sweep_file, a.sets, a.out_dir, a.jobs, a.quiet, argv0);
  if (c.outputs->parsed()) {
    std::fputs(wetdem::run::outputs_markdown().c_str(), stdout);
    return 0;
  }
  if (c.plot->parsed()) return wetdem::tools::run_python("plot_paper.py", a.dir, c.plot->remaining(), argv0);
  if (c.render->parsed()) return wetdem::tools::run_python("render.py", a.dir, c.render->remaining(), argv0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "wetdem: 2D discrete-element simulation of sheared wet and dry granular packs\n"
      "(Kovalcinova, Kondic et al., 'Energy dissipation in sheared wet granular assemblies')"};
  app.set_version_flag("--version", std::string("wetdem ") + WETDEM_VERSION_FULL);
  app.require_subcommand(1);
  Args a;
  const Cli c = define_cli(app, a);

  // A file size limit (ulimit -f) must not kill the run silently: with SIGXFSZ ignored the
  // write fails with EFBIG and the run stops with exit 1 naming the file, as on a full disk.
  std::signal(SIGXFSZ, SIG_IGN);

  // `wetdem plot DIR -- --totals` (docs/sweeps.md): a "--" would make CLI11 refuse the
  // options after it, which all go to the script anyway; it is dropped
  std::vector<char*> args(argv, argv + argc);
  if (argc > 2 && (std::string(argv[1]) == "plot" || std::string(argv[1]) == "render"))
    args.erase(std::remove_if(args.begin() + 2, args.end(), [](const char* s) { return std::string(s) == "--"; }),
               args.end());
  try {
    app.parse(static_cast<int>(args.size()), args.data());
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    // plot and render hand their options to a Python script: its options are part of the help
    if (rc == 0 && e.get_name() == "CallForHelp") {
      if (c.plot->parsed()) return wetdem::tools::print_script_help("plot_paper.py");
      if (c.render->parsed()) return wetdem::tools::print_script_help("render.py");
    }
    return rc == 0 ? 0 : 2;
  }

  try {
    return dispatch(a, c, argv[0]);
  } catch (const wetdem::InputError& e) {
    std::fprintf(stderr, "wetdem: error: %s\n", e.what());
    return 2;
  } catch (const wetdem::RuntimeError& e) {
    std::fprintf(stderr, "wetdem: runtime error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "wetdem: unexpected error: %s\n", e.what());
    return 1;
  }
}
