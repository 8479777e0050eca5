// output.h5md (issue 19, item 4, optional part): OUT/trajectory.h5 in the H5MD 1.1 layout,
// read back with the HDF5 C API: the H5MD metadata, one frame per snapshot with the steps
// of snapshots/index.csv, and the last frame equal to final_state.csv by id (bit for bit).
// A resumed run continues the file to the same contents as a run that never stopped.
// Without HDF5 in the build the key is refused (exit 2) and the reading tests are skipped.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

#include "support/test_support.hpp"

#ifdef WETDEM_TEST_HDF5
#include <hdf5.h>
#endif

namespace fs = std::filesystem;
using namespace wetdem;

namespace {

const std::string kCase =
    " --set protocol.period=200 --set protocol.servo_max_cycles=1 --set protocol.fixed_max_cycles=0"
    " --set protocol.fixed_min_cycles=0 --set protocol.measure_cycles=1 --set output.snapshot_every=1000"
    " --set output.h5md=true -q";

std::vector<std::vector<std::string>> csv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(test::read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    rows.push_back(f);
  }
  return rows;
}

#ifdef WETDEM_TEST_HDF5
std::vector<double> read_doubles(hid_t file, const char* name, std::vector<hsize_t>* dims) {
  const hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << name;
  const hid_t sp = H5Dget_space(d);
  dims->assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(sp)), 0);
  H5Sget_simple_extent_dims(sp, dims->data(), nullptr);
  hsize_t n = 1;
  for (auto x : *dims) n *= x;
  std::vector<double> v(n);
  if (n) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(sp);
  H5Dclose(d);
  return v;
}
#endif

}  // namespace

#ifdef WETDEM_TEST_HDF5
TEST(H5md, TrajectoryHasTheLayoutEveryFrameAndTheFinalState) {
  const std::string out = test::temp_dir("h5md");
  std::string log;
  ASSERT_EQ(test::run_cli("run --out " + out + kCase, &log), 0) << log;
  ASSERT_TRUE(fs::exists(out + "/trajectory.h5"));
  const hid_t f = H5Fopen((out + "/trajectory.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  // /h5md version [1, 1], creator wetdem
  {
    const hid_t g = H5Gopen2(f, "/h5md", H5P_DEFAULT);
    const hid_t a = H5Aopen(g, "version", H5P_DEFAULT);
    int v[2] = {0, 0};
    H5Aread(a, H5T_NATIVE_INT, v);
    EXPECT_EQ(v[0], 1);
    EXPECT_EQ(v[1], 1);
    H5Aclose(a);
    H5Gclose(g);
    EXPECT_GT(H5Aexists_by_name(f, "/h5md/creator", "name", H5P_DEFAULT), 0);
    EXPECT_GT(H5Aexists_by_name(f, "/h5md/author", "name", H5P_DEFAULT), 0);
    EXPECT_GT(H5Aexists_by_name(f, "/particles/all/box", "dimension", H5P_DEFAULT), 0);
  }
  const auto index = csv(out + "/snapshots/index.csv");
  const auto fin = csv(out + "/final_state.csv");
  const std::size_t frames = index.size() - 1, n = fin.size() - 1;
  std::vector<hsize_t> dims;
  const auto steps = read_doubles(f, "/particles/all/position/step", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{frames}));
  for (std::size_t k = 0; k < frames; ++k)
    EXPECT_EQ(static_cast<long long>(steps[k]), std::stoll(index[k + 1][0])) << k;
  const auto pos = read_doubles(f, "/particles/all/position/value", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{frames, n, 2}));
  const auto vel = read_doubles(f, "/particles/all/velocity/value", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{frames, n, 2}));
  const auto spin = read_doubles(f, "/particles/all/spin/value", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{frames, n}));
  read_doubles(f, "/particles/all/force/value", &dims);
  EXPECT_EQ(dims, (std::vector<hsize_t>{frames, n, 2}));
  const auto dia = read_doubles(f, "/particles/all/diameter", &dims);
  ASSERT_EQ(dims, (std::vector<hsize_t>{n}));
  // the velocity's time series shares the position's step dataset (an H5MD hard link)
  H5O_info_t a{}, b{};
  H5Oget_info_by_name(f, "/particles/all/position/step", &a, H5P_DEFAULT);
  H5Oget_info_by_name(f, "/particles/all/velocity/step", &b, H5P_DEFAULT);
  EXPECT_EQ(a.addr, b.addr);
  // the last frame is final_state.csv, row id, to the bit (both are shortest round-trip text / binary)
  const std::size_t last = (frames - 1) * n;
  for (std::size_t r = 1; r <= n; ++r) {
    const auto id = static_cast<std::size_t>(std::stoll(fin[r][0]));
    ASSERT_LT(id, n);
    EXPECT_EQ(pos[2 * (last + id)], std::stod(fin[r][1])) << id;
    EXPECT_EQ(pos[2 * (last + id) + 1], std::stod(fin[r][2])) << id;
    EXPECT_EQ(vel[2 * (last + id)], std::stod(fin[r][3])) << id;
    EXPECT_EQ(vel[2 * (last + id) + 1], std::stod(fin[r][4])) << id;
    EXPECT_EQ(spin[(frames - 1) * n + id], std::stod(fin[r][5])) << id;
    EXPECT_EQ(dia[id], std::stod(fin[r][6])) << id;
  }
  H5Fclose(f);
}

TEST(H5md, ResumedRunContinuesTheTrajectoryToTheSameFrames) {
  const std::string dir = test::temp_dir("h5md_resume");
  const std::string args = kCase + " --set protocol.measure_cycles=3 --set checkpoint.every=500";
  std::string log;
  ASSERT_EQ(test::run_cli("run --out " + dir + "/ref" + args, &log), 0) << log;
  // the same run stopped by SIGTERM after its first checkpoint, then resumed
  const std::string cut = dir + "/cut";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setsid();
    const std::string cmd = std::string(WETDEM_BINARY) + " run --out " + cut + args + " > " + dir + "/cut.log 2>&1";
    ::execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  int st = 0;
  bool ended = false;
  while (!fs::exists(cut + "/checkpoint.bin") && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    if (::waitpid(pid, &st, WNOHANG) == pid) {
      ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!ended) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ::kill(-pid, SIGTERM);
    ::waitpid(pid, &st, 0);
  }
  const bool interrupted = WIFEXITED(st) && WEXITSTATUS(st) == 128 + SIGTERM;
  if (!interrupted) GTEST_SKIP() << "the run ended before it could be stopped (exit status " << st << ")";
  ASSERT_EQ(test::run_cli("run --resume " + cut + " -q", &log), 0) << log;
  const hid_t fr = H5Fopen((dir + "/ref/trajectory.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t fc = H5Fopen((cut + "/trajectory.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(fr, 0);
  ASSERT_GE(fc, 0);
  for (const char* name :
       {"/particles/all/position/step", "/particles/all/position/time", "/particles/all/position/value",
        "/particles/all/velocity/value", "/particles/all/force/value", "/particles/all/spin/value"}) {
    std::vector<hsize_t> dr, dc;
    const auto a = read_doubles(fr, name, &dr), b = read_doubles(fc, name, &dc);
    EXPECT_EQ(dr, dc) << name;
    EXPECT_EQ(a, b) << name;
  }
  H5Fclose(fr);
  H5Fclose(fc);
}
#endif

TEST(H5md, KeyIsRefusedOrAcceptedAsTheBuildAllows) {
  const std::string out = test::temp_dir("h5md_key");
  std::string log;
  const int rc = test::run_cli("run --out " + out + "/r" + kCase + " --set time.t_end=1", &log);
#ifdef WETDEM_TEST_HDF5
  EXPECT_EQ(rc, 0) << log;
#else
  EXPECT_EQ(rc, 2) << log;
  EXPECT_NE(log.find("output.h5md"), std::string::npos) << log;
  EXPECT_NE(log.find("allowed: false"), std::string::npos) << log;
#endif
  EXPECT_EQ(test::run_cli("run --out " + out + "/s --set output.h5md=maybe -q", &log), 2) << log;
  EXPECT_NE(log.find("output.h5md"), std::string::npos) << log;
}
