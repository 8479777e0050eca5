// Bad inputs through the `wetdem` binary: every one must be refused with the right exit
// code and a message that names the key or line, the value and what is allowed.
//
// Why: the user meets these messages far more often than any physics. Each case here is
// also a row of the table in docs/reliability.md; set WETDEM_RELIABILITY_TABLE=FILE to
// have the test write the rows with the messages as the binary prints them now.
//
// Contract checked for every case:
//   exit 2 (bad input): nothing is written, the --out directory is not even created;
//   exit 1 (the run failed): what was done is kept (outputs as *.partial, a checkpoint
//          unless the failure was writing it, summary.json with status "failed").
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <ostream>
#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace fs = std::filesystem;
using wetdem::test::read_text;
using wetdem::test::temp_dir;
using wetdem::test::write_text;

namespace {

/// A short shear protocol (≈ 20000 steps) for the cases that must run a little.
const char* kShort =
    "--set protocol.period=100 --set protocol.compress_max_time=100 --set protocol.servo_max_cycles=1 "
    "--set protocol.fixed_max_cycles=1 --set protocol.measure_cycles=1";

const char* kGood = "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n2,0,0.1,0,0,1,system\n";
const char* kParticles = "--set scenario.type=particles --set particles.file={dir}/p.csv --set time.t_end=1";

struct Case {
  std::string name;      ///< test name
  std::string category;  ///< for the docs table
  std::string what;      ///< the input, in words
  std::string toml;      ///< content of {dir}/in.toml (empty: none)
  std::string csv;       ///< content of {dir}/p.csv (empty: none)
  std::string args;      ///< after "wetdem"; {dir} is the test's directory, --out {dir}/out is added for `run`
  int rc;
  std::vector<std::string> expect;  ///< substrings of the message
};

std::vector<Case> cases() {
  const std::string P = kParticles;
  // clang-format off: one case a row, as the table in docs/reliability.md reads
  return {
      // ---- the config file and TOML syntax
      {"ConfigFileMissing",
       "config file",
       "a config file that does not exist",
       "",
       "",
       "run {dir}/nope.toml",
       2,
       {"cannot read config file", "nope.toml", "No such file or directory"}},
      {"ConfigFileIsADirectory",
       "config file",
       "a directory given as the config file",
       "",
       "",
       "run {dir}",
       2,
       {"is a directory"}},
      {"MalformedTomlHeader",
       "TOML",
       "malformed TOML: an unclosed [section",
       "[time\ndt = 0.01\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:1:", "malformed TOML", "expected ']'"}},
      {"MalformedTomlString",
       "TOML",
       "malformed TOML: an unterminated string",
       "[time]\ndt = \"0.01\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "malformed TOML"}},
      {"MalformedTomlNoValue",
       "TOML",
       "malformed TOML: a key without a value",
       "[time]\ndt =\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "malformed TOML"}},
      {"DuplicateKey",
       "TOML",
       "the same key twice",
       "[time]\ndt = 0.01\ndt = 0.02\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:3:", "cannot redefine"}},
      {"NotUtf8",
       "TOML",
       "a binary file as config",
       "\xff\xfe\x01[time]\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:1:1:", "malformed TOML: invalid UTF-8 (byte 0xFF)"}},
      {"NonAsciiOutsideStrings",
       "TOML",
       "a non-ASCII character in a key: [time] dté = 0.01",
       "[time]\ndt\xc3\xa9 = 0.01\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:3:", "a non-ASCII character (byte 0xC3) outside a \"string\" or a # comment"}},
      {"NonAsciiAfterAValue",
       "TOML",
       "a non-ASCII character after a value: dt = 0.01é",
       "[time]\ndt = 0.01\xc3\xa9\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "malformed TOML", "saw a non-ASCII character"}},
      {"UnknownKeyMisspelt",
       "unknown key",
       "a misspelt key: [material] restitutoin",
       "[material]\nrestitutoin = 0.5\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "unknown key 'material.restitutoin'", "did you mean 'material.restitution'?"}},
      {"UnknownKeyFarFromAll",
       "unknown key",
       "a key that resembles none: [time] banana",
       "[time]\nbanana = 1\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "unknown key 'time.banana'"}},
      {"UnknownSection",
       "unknown key",
       "an unknown section [materials]",
       "[materials]\nrestitution = 0.5\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:1:", "unknown section [materials]", "did you mean [material]?", "[health]"}},
      {"KeyOutsideSection",
       "unknown key",
       "a key outside any section: dt = 0.01",
       "dt = 0.01\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:1:", "outside any [section]", "[time] dt"}},
      {"ArrayOfTables",
       "unknown key",
       "an array of tables [[material]]",
       "[[material]]\nkn = 1\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:1:", "array of tables", "[material]"}},
      // ---- wrong types
      {"StringForNumber",
       "wrong type",
       "a string for a number: dt = \"fast\"",
       "[time]\ndt = \"fast\"\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "'time.dt' must be a number", "(0, 0.2]", "the string \"fast\""}},
      {"NumberForBoolean",
       "wrong type",
       "a number for a boolean: enabled = 1",
       "[capillary]\nenabled = 1\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "'capillary.enabled' must be a boolean", "the whole number 1"}},
      {"FractionForInteger",
       "wrong type",
       "a fraction for a whole number: measure_cycles = 2.5",
       "[protocol]\nmeasure_cycles = 2.5\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "must be a whole number", "2.5"}},
      {"ArrayForNumber",
       "wrong type",
       "an array for a number: dt = [0.01]",
       "[time]\ndt = [0.01]\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "'time.dt' must be a number", "an array"}},
      {"TableForNumber",
       "wrong type",
       "an inline table for a number",
       "[time]\ndt = { a = 1 }\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "'time.dt' must be a number", "a table"}},
      {"BooleanForString",
       "wrong type",
       "a boolean for a string: rupture = true",
       "[capillary]\nrupture = true\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "'capillary.rupture' must be a string", "the boolean true"}},
      {"UnknownChoice",
       "wrong type",
       "a string not among the choices: rupture = \"foo\"",
       "[capillary]\nrupture = \"foo\"\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "\"foo\" is not allowed", "\"willett\"", "\"lian\""}},
      // ---- out of range
      {"RestitutionZero",
       "range",
       "material.restitution = 0",
       "",
       "",
       "run --set material.restitution=0",
       2,
       {"'material.restitution' = 0.0 is out of range", "allowed (0, 1]"}},
      {"RestitutionAboveOne",
       "range",
       "material.restitution = 1.5 (in a file)",
       "[material]\nrestitution = 1.5\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "= 1.5 is out of range", "allowed (0, 1]"}},
      {"DtZero",
       "range",
       "time.dt = 0",
       "",
       "",
       "run --set time.dt=0",
       2,
       {"'time.dt' = 0.0 is out of range", "(0, 0.2]"}},
      {"DtNegative",
       "range",
       "time.dt = -0.01",
       "",
       "",
       "run --set time.dt=-0.01",
       2,
       {"'time.dt' = -0.01 is out of range"}},
      {"VolumeZero",
       "range",
       "capillary.volume = 0",
       "",
       "",
       "run --set capillary.volume=0",
       2,
       {"'capillary.volume' = 0.0 is out of range", "(0, 1)"}},
      {"DiameterNegative",
       "range",
       "shear_cell.d_min = -0.8",
       "",
       "",
       "run --set shear_cell.d_min=-0.8",
       2,
       {"'shear_cell.d_min' = -0.8 is out of range", "(0, 10]"}},
      {"PInitZero",
       "range",
       "protocol.p_init = 0",
       "",
       "",
       "run --set protocol.p_init=0",
       2,
       {"'protocol.p_init' = 0.0 is out of range", "(0, 10]"}},
      {"KnNegative",
       "range",
       "material.kn = -1",
       "",
       "",
       "run --set material.kn=-1",
       2,
       {"'material.kn' = -1.0 is out of range"}},
      {"AlphaBinsZero",
       "range",
       "analysis.alpha_bins = 0",
       "",
       "",
       "run --set analysis.alpha_bins=0",
       2,
       {"'analysis.alpha_bins' = 0 is out of range", "[1, 1000]"}},
      {"ContactAngle90",
       "range",
       "capillary.contact_angle_deg = 90",
       "",
       "",
       "run --set capillary.contact_angle_deg=90",
       2,
       {"= 90.0 is out of range", "[0, 90)"}},
      {"MaxOverlapZero",
       "range",
       "health.max_overlap = 0",
       "",
       "",
       "run --set health.max_overlap=0",
       2,
       {"'health.max_overlap' = 0.0 is out of range", "(0, 1]"}},
      {"SeedNegative",
       "range",
       "scenario.seed = -1",
       "",
       "",
       "run --set scenario.seed=-1",
       2,
       {"'scenario.seed' = -1 is out of range"}},
      {"SurfaceTensionNan",
       "range",
       "capillary.surface_tension = nan",
       "[capillary]\nsurface_tension = nan\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "= nan is out of range"}},
      {"PeriodInf",
       "range",
       "protocol.period = inf",
       "[protocol]\nperiod = inf\n",
       "",
       "run {dir}/in.toml",
       2,
       {"in.toml:2:", "= inf is out of range"}},
      {"TEndHuge",
       "range",
       "time.t_end = 1e300 (more steps than a run can count)",
       "",
       "",
       "run --set time.t_end=1e300",
       2,
       {"time.t_end (--set time.t_end) = 1e+300", "allowed at most 1e+15 steps"}},
      // ---- --set
      {"SetWithoutEquals",
       "--set",
       "--set without '='",
       "",
       "",
       "run --set time.dt",
       2,
       {"--set 'time.dt': expected key=value"}},
      {"SetEmptyKey",
       "--set",
       "--set with an empty key",
       "",
       "",
       "run --set =3",
       2,
       {"--set '=3': expected key=value"}},
      {"SetUnknownKey",
       "--set",
       "--set with an unknown key",
       "",
       "",
       "run --set time.dtt=0.01",
       2,
       {"unknown key 'time.dtt'", "did you mean 'time.dt'?"}},
      {"SetNotANumber",
       "--set",
       "--set with a value that is not a number",
       "",
       "",
       "run --set time.dt=abc",
       2,
       {"--set time.dt: value 'abc' is not a number"}},
      {"SetUnknownScenario",
       "--set",
       "--set scenario.type=sphere",
       "",
       "",
       "run --set scenario.type=sphere",
       2,
       {"\"sphere\" is not allowed", "\"shear_cell\", \"particles\", \"lees_edwards\""}},
      {"FormationUnknown",
       "choice",
       "capillary.formation = near",
       "",
       "",
       "run --set capillary.formation=near",
       2,
       {"'capillary.formation' = \"near\" is not allowed", "\"contact\", \"distance\""}},
      {"FrictionNormalUnknown",
       "choice",
       "material.friction_normal = total",
       "",
       "",
       "run --set material.friction_normal=total",
       2,
       {"'material.friction_normal' = \"total\" is not allowed", "\"contact\", \"net\""}},
      {"SlipRuleUnknown",
       "choice",
       "material.slip_rule = none",
       "",
       "",
       "run --set material.slip_rule=none",
       2,
       {"\"scaled\", \"luding\", \"untruncated\""}},
      // ---- contradictions between keys
      {"LeesEdwardsZeroRate",
       "contradiction",
       "lees_edwards steady shear at shear_rate = 0",
       "",
       "",
       "run --set scenario.type=lees_edwards --set lees_edwards.shear_rate=0",
       2,
       {"lees_edwards.shear_rate (--set lees_edwards.shear_rate) = 0", "allowed a non-zero rate"}},
      {"LeesEdwardsGravity",
       "contradiction",
       "lees_edwards with gravity",
       "",
       "",
       "run --set scenario.type=lees_edwards --set physics.gravity=true",
       2,
       {"physics.gravity (--set physics.gravity) = true is not allowed with scenario.type = \"lees_edwards\""}},
      {"DminAboveDmax",
       "contradiction",
       "shear_cell.d_min > d_max",
       "",
       "",
       "run --set shear_cell.d_min=1.3",
       2,
       {"d_min = 1.3 is larger than shear_cell.d_max = 1.2"}},
      {"WallSpacingAboveWallD",
       "contradiction",
       "shear_cell.wall_spacing > wall_d (gaps in the walls)",
       "",
       "",
       "run --set shear_cell.wall_spacing=1.5",
       2,
       {"wall_spacing = 1.5 exceeds shear_cell.wall_d = 1", "gaps"}},
      {"AlphaMaxTooLarge",
       "contradiction",
       "protocol.alpha_max_deg = 20 (the walls would cross the pack)",
       "",
       "",
       "run --set protocol.alpha_max_deg=20",
       2,
       {"alpha_max_deg = 20 bends the walls", "reduce alpha_max_deg"}},
      {"ServoMinAboveMax",
       "contradiction",
       "protocol.servo_min_cycles > servo_max_cycles",
       "",
       "",
       "run --set protocol.servo_min_cycles=3",
       2,
       {"servo_min_cycles = 3 > protocol.servo_max_cycles = 2"}},
      {"FixedMinAboveMax",
       "contradiction",
       "protocol.fixed_min_cycles > fixed_max_cycles",
       "",
       "",
       "run --set protocol.fixed_min_cycles=3",
       2,
       {"fixed_min_cycles = 3 > protocol.fixed_max_cycles = 2"}},
      {"DtTooLargeForStiffness",
       "contradiction",
       "time.dt = 0.1, too large for the contact stiffness",
       "",
       "",
       "run --set time.dt=0.1",
       2,
       {"time.dt = 0.1 is too large for the stiffest pair", "allowed time.dt ≤ 0.0801"}},
      {"PeriodTooShort",
       "contradiction",
       "protocol.period shorter than 100 steps",
       "",
       "",
       "run --set protocol.period=1",
       2,
       {"protocol.period = 1 is shorter than 100 time steps"}},
      {"TooManyParticles",
       "contradiction",
       "shear_cell.n_particles more than the grid holds",
       "",
       "",
       "run --set shear_cell.n_particles=100000",
       2,
       {"n_particles = 100000 does not fit the grid of 546 sites"}},
      {"GridSpacingBelowDmax",
       "contradiction",
       "shear_cell.grid_spacing < d_max (overlapping start)",
       "",
       "",
       "run --set shear_cell.grid_spacing=1.0",
       2,
       {"grid_spacing = 1 is smaller than d_max = 1.2"}},
      {"GridTooLarge",
       "contradiction",
       "a grid of 1e12 sites",
       "",
       "",
       "run --set shear_cell.d_min=0.001 --set shear_cell.d_max=0.001 --set shear_cell.lx=1e6 --set shear_cell.ly=1e6 "
       "--set protocol.alpha_max_deg=0.001",
       2,
       {"grid sites: allowed at most 1e+08"}},
      {"PeriodicShearCell",
       "contradiction",
       "domain.periodic_x for the shear cell",
       "",
       "",
       "run --set domain.periodic_x=true",
       2,
       {"periodic_x/periodic_y are for the particles scenario"}},
      {"WallDampingUnstable",
       "contradiction",
       "walls.damping × dt above the stability limit",
       "",
       "",
       "run --set walls.damping=1000",
       2,
       {"damping × dt = 20", "allowed walls.damping ≤ 100"}},
      {"WallMassTooLight",
       "contradiction",
       "walls.mass too light for the time step",
       "",
       "",
       "run --set walls.mass=0.01",
       2,
       {"walls.mass (--set walls.mass) = 0.01 is too light", "allowed walls.mass ≥ 0.09475"}},
      {"SampleEveryLongerThanCycle",
       "contradiction",
       "analysis.sample_every longer than a cycle",
       "",
       "",
       "run --set analysis.sample_every=1000000",
       2,
       {"longer than a shear cycle (100000 steps"}},
      {"ParticlesWithoutTEnd",
       "contradiction",
       "particles scenario without time.t_end",
       "",
       kGood,
       "run --set scenario.type=particles --set particles.file={dir}/p.csv",
       2,
       {"needs time.t_end > 0"}},
      {"ParticlesWithoutFile",
       "contradiction",
       "particles scenario without particles.file",
       "",
       "",
       "run --set scenario.type=particles --set time.t_end=1",
       2,
       {"needs particles.file"}},
      {"PeriodicBoxInverted",
       "contradiction",
       "domain.periodic_x with xhi ≤ xlo",
       "",
       kGood,
       "run " + P + " --set domain.periodic_x=true",
       2,
       {"domain.periodic_x needs domain.xhi > domain.xlo"}},
      {"PeriodicBoxTooSmall",
       "contradiction",
       "a periodic box smaller than twice the interaction range",
       "",
       kGood,
       "run " + P + " --set domain.periodic_x=true --set domain.xlo=-1 --set domain.xhi=1.4",
       2,
       {"domain.xhi − domain.xlo = 2.4 is too small", "enlarge the box"}},
      // ---- particle CSV
      {"CsvMissing",
       "particle CSV",
       "particles.file that does not exist",
       "",
       "",
       "run --set scenario.type=particles --set particles.file={dir}/nope.csv --set time.t_end=1",
       2,
       {"particles.file '", "nope.csv' does not exist"}},
      {"CsvEmpty", "particle CSV", "an empty CSV", "", " ", "run " + P, 2, {"p.csv: empty file"}},
      {"CsvHeaderOnly",
       "particle CSV",
       "a CSV with a header and no rows",
       "",
       "x,y,vx,vy,omega,d,group\n",
       "run " + P,
       2,
       {"p.csv: the header (line 1) is followed by no particle rows"}},
      {"CsvMissingColumn",
       "particle CSV",
       "a CSV without the omega column",
       "",
       "x,y,vx,vy,d,group\n0,0,0,0,1,system\n",
       "run " + P,
       2,
       {"p.csv:1: the header lacks column 'omega'"}},
      {"CsvDuplicateColumn",
       "particle CSV",
       "a CSV with the column x twice",
       "",
       "x,y,vx,vy,omega,d,group,x\n0,0,0,0,0,1,system,0\n",
       "run " + P,
       2,
       {"p.csv:1: column 'x' appears twice"}},
      {"CsvUnknownColumn",
       "particle CSV",
       "a CSV with an unknown column",
       "",
       "x,y,vx,vy,omega,d,group,color\n0,0,0,0,0,1,system,red\n",
       "run " + P,
       2,
       {"p.csv:1: unknown column 'color'"}},
      {"CsvBadNumber",
       "particle CSV",
       "a bad number on line 4",
       "",
       "x,y,vx,vy,omega,d,group\n# a comment\n0,0,0,0,0,1,system\n2,0,0,0,0,1x,system\n",
       "run " + P,
       2,
       {"p.csv:4: column 'd' = '1x' is not a finite number"}},
      {"CsvNan",
       "particle CSV",
       "NaN in a CSV",
       "",
       "x,y,vx,vy,omega,d,group\n0,nan,0,0,0,1,system\n",
       "run " + P,
       2,
       {"p.csv:2: column 'y' = 'nan' is not a finite number"}},
      {"CsvEmptyField",
       "particle CSV",
       "an empty field",
       "",
       "x,y,vx,vy,omega,d,group\n0,,0,0,0,1,system\n",
       "run " + P,
       2,
       {"p.csv:2: column 'y' = '' is not a finite number"}},
      {"CsvDiameterZero",
       "particle CSV",
       "d = 0",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,0,system\n",
       "run " + P,
       2,
       {"p.csv:2: column 'd' = 0 must be > 0"}},
      {"CsvDiameterNegative",
       "particle CSV",
       "d < 0",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,-1,system\n",
       "run " + P,
       2,
       {"p.csv:2: column 'd' = -1 must be > 0"}},
      {"CsvUnknownGroup",
       "particle CSV",
       "an unknown group",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,wall\n",
       "run " + P,
       2,
       {"p.csv:2: column 'group' = 'wall' is not one of system, fixed, driven"}},
      {"CsvNoSystemParticle",
       "particle CSV",
       "no system particle",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,fixed\n",
       "run " + P,
       2,
       {"p.csv: no particle has group 'system'"}},
      {"CsvWrongFieldCount",
       "particle CSV",
       "a row with too few fields",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1\n",
       "run " + P,
       2,
       {"p.csv:2: 6 fields, the header (line 1) has 7 columns"}},
      {"CsvOverlappingParticles",
       "particle CSV",
       "two particles at the same place",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n0,0,0,0,0,1,system\n",
       "run " + P,
       2,
       {"1 pair of disks overlap by more than health.max_overlap", "an overlap of 1 of the smaller diameter",
        "Move them apart"}},
      {"CsvIsADirectory",
       "particle CSV",
       "particles.file is a directory",
       "",
       "",
       "run --set scenario.type=particles --set particles.file={dir} --set time.t_end=1",
       2,
       {"is a directory, not a CSV file"}},
      // ---- shear_cell.packing (docs/extend.md) and domain.area
      {"PackingOutsideTheWalls",
       "packing",
       "shear_cell.packing with a particle outside the walls",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n30,2,0,0,0,1,system\n",
       "run --set shear_cell.packing={dir}/p.csv",
       2,
       {"particle 1 (data row 2) at (30, 2) with d = 1 is outside the walls or overlaps them",
        "x ∈ [-23.5, 23.5], y ∈ [-8.5, 8.5]"}},
      {"PackingOverlapsAWall",
       "packing",
       "shear_cell.packing with a disk pressing into the top wall",
       "",
       "x,y,vx,vy,omega,d,group\n0,8.4,0,0,0,1.2,system\n",
       "run --set shear_cell.packing={dir}/p.csv",
       2,
       {"particle 0 (data row 1) at (0, 8.4) with d = 1.2 is outside the walls or overlaps them",
        "up to an overlap of 0.4"}},
      {"PackingWithAWallRow",
       "packing",
       "shear_cell.packing with a row of group fixed",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,1,system\n2,0,0,0,0,1,fixed\n",
       "run --set shear_cell.packing={dir}/p.csv",
       2,
       {"particle 1 (data row 2) has group 'fixed': a packing holds the system particles only"}},
      {"PackingHugeDiameter",
       "packing",
       "shear_cell.packing with d = 9 (more than half the cell's height)",
       "",
       "x,y,vx,vy,omega,d,group\n0,0,0,0,0,9,system\n",
       "run --set shear_cell.packing={dir}/p.csv",
       2,
       {"particle 0 (data row 1) at (0, 0) has d = 9: allowed 0 < d ≤ 8.5"}},
      {"PackingMissing",
       "packing",
       "shear_cell.packing that does not exist",
       "",
       "",
       "run --set shear_cell.packing={dir}/nope.csv",
       2,
       {"shear_cell.packing '", "nope.csv' does not exist"}},
      {"PackingInTheParticlesScenario",
       "packing",
       "shear_cell.packing in the particles scenario",
       "",
       kGood,
       "run " + P + " --set shear_cell.packing={dir}/p.csv",
       2,
       {"shear_cell.packing is for scenario.type = \"shear_cell\""}},
      {"AreaInTheShearCell",
       "contradiction",
       "domain.area for the shear cell",
       "",
       "",
       "run --set domain.area=100",
       2,
       {"domain.area (--set domain.area) = 100 is for the particles scenario"}},
      {"AreaOfAFullyPeriodicBox",
       "contradiction",
       "domain.area with a box periodic in x and y",
       "",
       kGood,
       "run " + P +
           " --set domain.periodic_x=true --set domain.periodic_y=true --set domain.xhi=10 --set domain.yhi=10 "
           "--set domain.area=50",
       2,
       {"a box periodic in x and y takes the stress tensor's area from the box, (xhi − xlo)(yhi − ylo) = 100"}},
      // ---- command line
      {"ResumeWithConfig",
       "command line",
       "--resume together with a CONFIG",
       "",
       "",
       "run {dir}/in.toml --resume {dir}",
       2,
       {"--resume takes the config from the checkpoint: give no CONFIG with it"}},
      {"ResumeWithSetOfAKeyThatIsNoEndCondition",
       "command line",
       "--resume with --set of a key that is not an end condition",
       "",
       "",
       "run --resume {dir} --set time.dt=0.01",
       2,
       {"time.dt cannot change when a run continues",
        "--resume may change only: protocol.measure_cycles, lees_edwards.measure_cycles, time.t_end",
        "--from DIR --out NEW"}},
      {"FromNotARun",
       "command line",
       "--from a directory that holds no run",
       "",
       "",
       "run --from {dir} --out {dir}/new",
       2,
       {"is missing: this is not the directory of a wetdem run"}},
      {"ResumeNoCheckpoint",
       "command line",
       "--resume of a directory without checkpoint",
       "",
       "",
       "run --resume {dir}",
       2,
       {"no checkpoint at", "nothing to resume"}},
      {"ThreadsZero",
       "command line",
       "--threads 0",
       "",
       "",
       "run --threads 0",
       2,
       {"--threads", "not in range 1 to 1024"}},
      {"UnknownOption", "command line", "an unknown option", "", "", "run --bogus", 2, {"--bogus"}},
      // ---- output directory
      {"OutParentIsAFile",
       "output directory",
       "--out under a regular file",
       "",
       "",
       "run --out {dir}/afile/out",
       2,
       {"output directory '", "afile/out' cannot be created: Not a directory"}},
      {"OutUnderProc",
       "output directory",
       "--out under /proc/self",
       "",
       "",
       "run --out /proc/self/wetdem_out",
       2,
       {"output directory '/proc/self/wetdem_out' cannot be created"}},
      {"OutEmpty",
       "output directory",
       "--out \"\"",
       "",
       "",
       "run --out ''",
       2,
       {"output directory: the path is empty"}},
      {"SnapshotsDirIsAFile",
       "output directory",
       "OUT/snapshots exists as a regular file",
       "",
       "",
       "run --set output.snapshot_every=100 --out {dir}/pre/out",
       2,
       {"snapshots' cannot be created"}},
  };
  // clang-format on
}

std::string substitute(std::string s, const std::string& dir) {
  for (std::size_t p; (p = s.find("{dir}")) != std::string::npos;) s.replace(p, 5, dir);
  return s;
}

/// The message as the docs show it: the test directory replaced by DIR, one line.
std::string for_docs(std::string msg, const std::string& dir) {
  for (std::size_t p; (p = msg.find(dir)) != std::string::npos;) msg.replace(p, dir.size(), "DIR");
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  while (!msg.empty() && (msg.front() == '\n' || msg.front() == ' ')) msg.erase(0, 1);
  std::string out;
  for (char c : msg) out += c == '\n' ? ' ' : (c == '|' ? '/' : c);
  return out;
}

void add_doc_row(const std::string& category, const std::string& what, int rc, const std::string& msg) {
  const char* path = std::getenv("WETDEM_RELIABILITY_TABLE");
  if (!path) return;
  std::ofstream o(path, std::ios::app);
  o << "| " << category << " | " << what << " | " << rc << " | `" << msg << "` |\n";
}

// ctest shows the case's name, not its bytes
void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

class BadInput : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(BadInput, IsRefusedWithItsExitCodeAndMessageAndLeavesNothing) {
  const Case& c = GetParam();
  const std::string dir = temp_dir("bad_" + c.name);
  if (!c.toml.empty()) write_text(dir + "/in.toml", c.toml);
  if (!c.csv.empty()) write_text(dir + "/p.csv", c.csv == " " ? "" : c.csv);
  write_text(dir + "/afile", "a regular file\n");
  fs::create_directories(dir + "/pre/out");
  write_text(dir + "/pre/out/snapshots", "a regular file where the snapshots directory goes\n");
  std::string args = substitute(c.args, dir);
  const bool is_run = args.rfind("run", 0) == 0;
  std::string out = dir + "/out";
  if (is_run && args.find("--out") == std::string::npos && args.find("--resume") == std::string::npos)
    args += " --out " + out;
  if (args.find("--out ") != std::string::npos) {
    const auto p = args.find("--out ") + 6;
    out = args.substr(p, args.find(' ', p) == std::string::npos ? std::string::npos : args.find(' ', p) - p);
  }
  const auto before = fs::exists(dir + "/pre/out") ? std::distance(fs::directory_iterator(dir + "/pre/out"), {}) : 0;
  std::string msg;
  const int rc = wetdem::test::run_cli(args + " -q", &msg);
  EXPECT_EQ(rc, c.rc) << msg;
  for (const auto& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << "expected '" << e << "' in:\n" << msg;
  EXPECT_EQ(msg.find("unexpected error"), std::string::npos) << msg;
  if (c.rc == 2) {
    // nothing written: the output directory was not created (or, if it existed, is as it was)
    if (out.rfind(dir + "/pre/", 0) == 0) {
      EXPECT_EQ(std::distance(fs::directory_iterator(dir + "/pre/out"), {}), before);
    } else if (!out.empty() && out != "''") {
      EXPECT_FALSE(fs::exists(out)) << out << " was created";
    }
    EXPECT_FALSE(fs::exists(dir + "/out"));
  }
  add_doc_row(c.category, c.what, rc, for_docs(msg, dir));
  if (!HasFailure()) fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Cases, BadInput, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& i) { return i.param.name; });

// ---------------------------------------------------------------- runtime failures (exit 1)

namespace {

/// The state a failed run must leave: outputs so far, a summary that says why.
void expect_failed_run_kept(const std::string& out, const std::string& status_failure, bool checkpoint) {
  EXPECT_TRUE(fs::exists(out + "/config.toml"));
  EXPECT_TRUE(fs::exists(out + "/timeseries.csv.partial"));
  EXPECT_FALSE(fs::exists(out + "/timeseries.csv"));
  EXPECT_EQ(fs::exists(out + "/checkpoint.bin"), checkpoint);
  const std::string summary = read_text(out + "/summary.json");
  EXPECT_NE(summary.find("\"status\": \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"failure\": \"" + status_failure + "\""), std::string::npos) << summary;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
}

}  // namespace

TEST(BadInputRuntime, FileSizeLimitFailsTheRunWithCannotWrite) {
  // a full disk, simulated without privileges: a file size limit (SIGXFSZ ignored, so a
  // write beyond it fails with EFBIG, as a full disk fails with ENOSPC)
  const std::string dir = temp_dir("bad_fsize");
  const std::string out = dir + "/out";
  std::string msg;
  // (output.events off: its rows, many in a compression, would reach the limit first)
  const int rc = std::system(fmt::format("bash -c \"trap '' XFSZ; ulimit -f 100; exec {} run -q {} "
                                         "--set output.final_snapshot=false --set output.events=false --out {}\" > "
                                         "{}/log 2>&1",
                                         WETDEM_BINARY, kShort, out, dir)
                                 .c_str());
  msg = read_text(dir + "/log");
  ASSERT_TRUE(WIFEXITED(rc)) << msg;
  EXPECT_EQ(WEXITSTATUS(rc), 1) << msg;
  EXPECT_NE(msg.find("runtime error: cannot write '" + out + "/checkpoint.new.bin': File too large"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("start the run again"), std::string::npos) << msg;
  expect_failed_run_kept(out, "io", false);
  add_doc_row("disk full", "a file size limit (ulimit -f 100, simulates a full disk without root)", WEXITSTATUS(rc),
              for_docs(msg, dir));
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(BadInputRuntime, FullDiskFailsTheRunWithCannotWrite) {
  // a real full disk: a 64 KiB tmpfs (needs CAP_SYS_ADMIN, e.g. root in a container)
  const std::string dir = temp_dir("bad_fulldisk");
  const std::string mnt = dir + "/mnt";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno)
                 << "): covered by FileSizeLimitFailsTheRunWithCannotWrite";
  const std::string out = mnt + "/out";
  std::string msg;
  const int rc = wetdem::test::run_cli(
      fmt::format("run -q {} --set checkpoint.every=2000 --set output.events=false --out {}", kShort, out), &msg);
  EXPECT_EQ(rc, 1) << msg;
  EXPECT_NE(msg.find("runtime error: cannot write '" + out + "/checkpoint.new.bin': No space left on device"),
            std::string::npos)
      << msg;
  EXPECT_TRUE(fs::exists(out + "/timeseries.csv.partial"));
  EXPECT_FALSE(fs::exists(out + "/checkpoint.bin"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary left: " << e.path();
  add_doc_row("disk full", "a full disk (a 64 KiB tmpfs as --out)", rc, for_docs(msg, dir));
  ::umount(mnt.c_str());
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(BadInputRuntime, ReadOnlyFileSystemIsRefusedBeforeAnything) {
  // unwritable output directory where chmod cannot help (tests run as root): a read-only mount
  const std::string dir = temp_dir("bad_rofs");
  const std::string mnt = dir + "/mnt";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", MS_RDONLY, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a tmpfs here (" << std::strerror(errno) << ")";
  std::string msg;
  const int rc = wetdem::test::run_cli(fmt::format("run -q --out {}/out", mnt), &msg);
  EXPECT_EQ(rc, 2) << msg;
  EXPECT_NE(msg.find("cannot be created: Read-only file system"), std::string::npos) << msg;
  add_doc_row("output directory", "--out on a read-only file system", rc, for_docs(msg, dir));
  ::umount(mnt.c_str());
  if (!HasFailure()) fs::remove_all(dir);
}

TEST(BadInputRuntime, HealthFailureKeepsTheOutputsSoFar) {
  const std::string dir = temp_dir("bad_health");
  const std::string out = dir + "/out";
  std::string msg;
  const int rc =
      wetdem::test::run_cli(fmt::format("run -q {} --set health.max_overlap=0.001 --out {}", kShort, out), &msg);
  EXPECT_EQ(rc, 1) << msg;
  EXPECT_NE(msg.find("overlap by"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit health.max_overlap = 0.001"), std::string::npos) << msg;
  expect_failed_run_kept(out, "health", true);
  EXPECT_TRUE(fs::exists(out + "/final_state.csv"));
  add_doc_row("health", "health.max_overlap = 0.001 (an overlap limit the run must break)", rc, for_docs(msg, dir));
  if (!HasFailure()) fs::remove_all(dir);
}
