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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "wetdem: 2D discrete-element simulation of sheared wet and dry granular packs\n"
      "(Kovalcinova, Kondic et al., 'Energy dissipation in sheared wet granular assemblies')"};
  app.set_version_flag("--version", std::string("wetdem ") + WETDEM_VERSION_FULL);
  app.require_subcommand(1);

  std::string cfg_file, out_dir = "out", resume_dir;
  std::vector<std::string> sets;
  int threads = 1;
  bool quiet = false, force = false;

  auto* run =
      app.add_subcommand("run", "run a simulation (no CONFIG: the built-in default, a shortened wet shear cell)");
  run->add_option("config", cfg_file, "config file (TOML)");
  add_set_option(run, sets, "override a key: --set section.key=value (repeatable)");
  auto* out_opt = run->add_option("--out", out_dir, "output directory")->capture_default_str();
  run->add_option("--threads", threads, "OpenMP threads (results are identical for any number)")
      ->check(CLI::Range(1, 1024));
  run->add_flag("--quiet,-q", quiet, "no progress lines");
  auto* resume_opt =
      run->add_option("--resume", resume_dir,
                      "continue the run in DIR from its last checkpoint (with --set: changed end conditions, "
                      "which may extend a finished run; docs/extend.md)");
  std::string from_dir;
  auto* from_opt =
      run->add_option("--from", from_dir,
                      "start a new run (CONFIG, --out NEW) from the last state of the run in DIR: particles, "
                      "springs and bridges (docs/extend.md)");
  run->add_flag(
      "--force,--overwrite", force,
      "start afresh in an --out that holds a complete earlier run (replaces only the files wetdem wrote there)");

  auto* cfg = app.add_subcommand("config", "print the fully resolved config, every default included, with comments");
  cfg->add_option("config", cfg_file, "config file (TOML)");
  bool markdown = false;
  cfg->add_flag("--markdown", markdown, "print the reference of every key as a Markdown table (docs/config.md)");
  add_set_option(cfg, sets, "override a key (repeatable)");

  std::string sweep_file;
  int jobs = 1;
  auto* sweep = app.add_subcommand("sweep", "run a grid of configs (base config × lists of overrides × seeds)");
  sweep->add_option("sweep", sweep_file, "sweep file (TOML)")->required();
  sweep->add_option("--jobs", jobs, "runs at a time on this machine")->check(CLI::Range(1, 1024));
  sweep->add_option("--out", out_dir, "sweep output directory")->capture_default_str();
  sweep->add_flag("--quiet,-q", quiet, "no progress lines");
  add_set_option(sweep, sets, "override a key in every run, like a line of the sweep file's [set] (repeatable)");

  // hidden: the column tables of docs/outputs.md (scripts/gen_outputs_doc.sh)
  auto* outputs = app.add_subcommand("outputs", "")->group("");
  outputs->add_flag("--markdown", markdown, "print the column tables of docs/outputs.md");

  std::string dir;
  auto* plot = app.add_subcommand(
      "plot", "draw the paper's figures (PNG, PDF) from a run or sweep directory (options: wetdem plot --help)");
  plot->add_option("dir", dir, "run or sweep output directory")->required();
  auto* render = app.add_subcommand(
      "render", "draw pictures of the pack (PNG) and a movie of a cycle (MP4) (options: wetdem render --help)");
  render->add_option("dir", dir, "run output directory with snapshots")->required();
  // everything after DIR goes to the script unchanged (options included, in order)
  plot->prefix_command();
  render->prefix_command();

  // A file size limit (ulimit -f) must not kill the run silently: with SIGXFSZ ignored the
  // write fails with EFBIG and the run stops with exit 1 naming the file, as on a full disk.
  std::signal(SIGXFSZ, SIG_IGN);

  // `wetdem plot DIR -- --totals` (docs/sweeps.md): a "--" would make CLI11 refuse the
  // options after it, which all go to the script anyway; it is dropped
  std::vector<char*> args(argv, argv + argc);
  if (argc > 2 && (std::string(argv[1]) == "plot" || std::string(argv[1]) == "render"))
    args.erase(std::remove_if(args.begin() + 2, args.end(), [](const char* a) { return std::string(a) == "--"; }),
               args.end());
  try {
    app.parse(static_cast<int>(args.size()), args.data());
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    // plot and render hand their options to a Python script: its options are part of the help
    if (rc == 0 && e.get_name() == "CallForHelp") {
      if (plot->parsed()) return wetdem::tools::print_script_help("plot_paper.py");
      if (render->parsed()) return wetdem::tools::print_script_help("render.py");
    }
    return rc == 0 ? 0 : 2;
  }

  try {
    if (run->parsed()) {
      wetdem::RunOptions opt;
      opt.threads = threads;
      opt.quiet = quiet;
      opt.force = force;
      // --resume given (even as "", an unset shell variable) means resume: never a fresh run
      if (resume_opt->count() > 0) {
        if (resume_dir.empty())
          throw wetdem::InputError(
              "--resume: the directory is empty (an unset shell variable?); give the --out directory of "
              "the run to continue");
        if (force) throw wetdem::InputError("--force is for a fresh run; --resume continues the run in its directory");
        if (!cfg_file.empty())
          throw wetdem::InputError(
              "--resume takes the config from the checkpoint: give no CONFIG with it (--set may change "
              "its end conditions, docs/extend.md; for other changes: wetdem run CONFIG --from DIR --out NEW)");
        if (from_opt->count() > 0)
          throw wetdem::InputError("--from starts a new run; --resume continues the run in its directory");
        if (out_opt->count() > 0) {
          std::error_code ec;
          if (!std::filesystem::equivalent(out_dir, resume_dir, ec))
            throw wetdem::InputError(
                fmt::format("--resume '{}' --out '{}': a resumed run continues in its own directory and "
                            "writes nowhere else; give no --out (to start a new run from its state in "
                            "another directory: --from {} --out {})",
                            resume_dir, out_dir, resume_dir, out_dir));
        }
        opt.resume = true;
        opt.resume_sets = sets;
        opt.out_dir = resume_dir;
        return wetdem::run_simulation(wetdem::config_tree(), opt);
      }
      if (from_opt->count() > 0) {
        if (from_dir.empty())
          throw wetdem::InputError(
              "--from: the directory is empty (an unset shell variable?); give the --out directory of the "
              "run whose last state the new run starts from");
        if (out_opt->count() == 0)
          throw wetdem::InputError(
              "--from DIR needs --out NEW: the new run's own directory (it never writes into DIR)");
        opt.from_dir = from_dir;
        opt.config_file_given = !cfg_file.empty();
      }
      opt.out_dir = out_dir;
      opt.builtin_default = cfg_file.empty() && sets.empty() && from_opt->count() == 0;
      return wetdem::run_simulation(make_tree(cfg_file, sets), opt);
    }
    if (cfg->parsed() && markdown) {
      std::fputs(wetdem::config::reference_markdown(*wetdem::config_registry()).c_str(), stdout);
      return 0;
    }
    if (cfg->parsed()) {
      const auto tree = make_tree(cfg_file, sets);
      const auto c = wetdem::resolve(tree);
      std::fputs(wetdem::config::render(tree, wetdem::resolved_extras(c)).c_str(), stdout);
      return 0;
    }
    if (sweep->parsed()) return wetdem::sweep::run_sweep(sweep_file, sets, out_dir, jobs, quiet, argv[0]);
    if (outputs->parsed()) {
      std::fputs(wetdem::run::outputs_markdown().c_str(), stdout);
      return 0;
    }
    if (plot->parsed()) return wetdem::tools::run_python("plot_paper.py", dir, plot->remaining(), argv[0]);
    if (render->parsed()) return wetdem::tools::run_python("render.py", dir, render->remaining(), argv[0]);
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
  return 0;
}
