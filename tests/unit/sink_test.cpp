// Files written in pieces (io/files.hpp Sink, AtomicFile; io/binio.hpp BinWriter modes).
//
// Why: snapshots, final states and checkpoints of large packs are written as they are
// formatted, through a buffer drained every Sink::kDrain bytes, instead of being held
// whole in a string. The file must be byte for byte the text the whole-string functions
// give (the formats are contracts), appear only whole (a reader never sees a half file),
// and leave the old file untouched when writing fails half-way. The rows of a large file
// may be formatted on several threads: the text must be the one of one thread.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/hash.hpp"
#include "io/binio.hpp"
#include "io/files.hpp"
#include "io/snapshot.hpp"
#include "support/test_support.hpp"

using namespace wetdem;
using wetdem::test::read_text;
using wetdem::test::temp_dir;
using wetdem::test::write_text;
namespace fs = std::filesystem;

namespace {

/// Files of `dir` whose name holds ".tmp." (what an AtomicFile writes before its commit).
int temporaries(const std::string& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) ++n;
  return n;
}

/// A frame of n particles on a jittered lattice, each touching its right neighbour, with
/// numbers of every kind the writers format (a NaN D²min, negative values, losses).
struct Frame {
  Particles p;
  Domain dom;
  std::vector<double> d2min;
  explicit Frame(std::size_t n) {
    p.resize(n);
    p.n_system = n;
    for (std::size_t k = 0; k < n; ++k) {
      const double a = static_cast<double>(k);
      p.x[k] = static_cast<double>(k % 100) + 0.01 * std::sin(a);
      p.y[k] = static_cast<double>(k / 100) + 0.01 * std::cos(a);
      p.vx[k] = 1e-3 * std::sin(3 * a);
      p.vy[k] = -2e-4 * std::cos(5 * a);
      p.omega[k] = 1e-2 * std::sin(7 * a);
      p.fx[k] = std::cos(a) / 3;
      p.fy[k] = -std::sin(a) / 7;
      p.tq[k] = 1e-5 * a;
      p.d[k] = 1.02 + 0.1 * std::sin(11 * a);
      p.group[k] = Group::system;
      p.wall[k] = -1;
      p.id[k] = static_cast<std::int32_t>(n - 1 - k);
    }
    dom.periodic_x = true;
    dom.xlo = -0.5;
    dom.xhi = 99.5;
    d2min.assign(n, 0.25);
    d2min[1] = std::nan("");
  }
  SnapshotFrame frame(bool losses) const {
    std::vector<SnapshotData::Edge> edges;
    for (std::size_t k = 0; k + 1 < p.size(); ++k) {
      if (k % 100 == 99) continue;
      SnapshotData::Edge e{static_cast<std::int32_t>(k),
                           static_cast<std::int32_t>(k + 1),
                           0.1 * std::sin(k * 1.0),
                           -0.02,
                           k % 3 == 0 ? 0.004 : 0.0,
                           k % 2 == 0,
                           k % 3 == 0};
      e.dx = p.x[k] - p.x[k + 1];
      e.dy = p.y[k] - p.y[k + 1];
      e.overlap = 0.5 * (p.d[k] + p.d[k + 1]) - std::hypot(e.dx, e.dy);
      e.loss = {1e-9 * static_cast<double>(k), 2e-9, 3e-9 / static_cast<double>(k + 1)};
      edges.push_back(e);
    }
    SnapshotFrame f{p, dom, 12.5, 0.1, 3, 625, snapshot_data(p, std::move(edges), d2min), {}};
    if (losses) {
      f.data.losses = true;
      for (std::size_t c = 0; c < f.data.loss.size(); ++c)
        f.data.loss[c].assign(p.size(), 1e-7 * static_cast<double>(c));
    }
    return f;
  }
};

template <class Write>
std::string through_file(const std::string& path, Write&& write) {
  io::AtomicFile f(path);
  write(f.out());
  f.commit();
  return read_text(path);
}

}  // namespace

TEST(Sink, AtomicFileWritesPiecesOfEverySizeInOrder) {
  const std::string dir = temp_dir("sink_pieces");
  std::string expect;
  {
    io::AtomicFile f(dir + "/out.txt");
    for (int k = 0; k < 40000; ++k) {
      f.out().print("{},{}\n", k, 0.1 * k);
      expect += fmt::format("{},{}\n", k, 0.1 * k);
      if (k % 9999 == 0) {  // pieces longer than the buffer go straight to the file
        const std::string big(io::Sink::kDrain + 17, static_cast<char>('a' + k % 26));
        f.out().put(big);
        expect += big;
      }
    }
    f.out().num(std::nan(""));
    f.out().num(-INFINITY);
    f.out().put('\n');
    expect += "nan-inf\n";
    EXPECT_FALSE(fs::exists(dir + "/out.txt"));  // nothing under the name before the commit
    f.commit();
  }
  ASSERT_GT(expect.size(), 4 * io::Sink::kDrain);
  EXPECT_EQ(read_text(dir + "/out.txt"), expect);
  EXPECT_EQ(temporaries(dir), 0);
}

TEST(Sink, AFailedWriteLeavesTheOldFileAndNoTemporary) {
  const std::string dir = temp_dir("sink_fail");
  write_text(dir + "/out.txt", "the old file\n");
  try {
    io::AtomicFile f(dir + "/out.txt");
    for (int k = 0; k < 300000; ++k) f.out().print("{} {}\n", k, 1.0 / (k + 1));  // several drains
    EXPECT_EQ(temporaries(dir), 1);
    throw std::runtime_error("formatting failed half-way");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read_text(dir + "/out.txt"), "the old file\n");
  EXPECT_EQ(temporaries(dir), 0);
}

TEST(Sink, Base64IsRfc4648) {
  // RFC 4648, section 10
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  std::string bytes;
  for (int k = 0; k < 10000; ++k) bytes += static_cast<char>((k * 37) & 255);
  const std::string e = base64(bytes);
  ASSERT_EQ(e.size(), (bytes.size() + 2) / 3 * 4);
  EXPECT_EQ(e.substr(0, 8), "ACVKb5S5");  // 00 25 4a 6f 94 b9
}

TEST(Sink, SnapshotFilesAreTheWholeStringsTextByteForByte) {
  const std::string dir = temp_dir("sink_snapshot");
  const Frame fr(30000);  // each file several times Sink::kDrain
  for (const bool losses : {false, true}) {
    const SnapshotFrame f = fr.frame(losses);
    for (const char* enc : {"ascii", "base64"}) {
      const std::string whole = particles_vtp(f, enc);
      ASSERT_GT(whole.size(), 2 * io::Sink::kDrain) << enc;
      EXPECT_EQ(through_file(dir + "/p.vtp", [&](io::Sink& s) { particles_vtp(s, f, enc); }), whole) << enc;
      EXPECT_EQ(through_file(dir + "/c.vtp", [&](io::Sink& s) { contacts_vtp(s, f, enc); }), contacts_vtp(f, enc))
          << enc;
    }
    const std::string csv = contacts_csv(f);
    ASSERT_GT(csv.size(), 2 * io::Sink::kDrain);
    EXPECT_EQ(through_file(dir + "/c.csv", [&](io::Sink& s) { contacts_csv(s, f); }), csv);
    EXPECT_EQ(through_file(dir + "/c.dump", [&](io::Sink& s) { contacts_dump_local(s, f); }), contacts_dump_local(f));
    EXPECT_EQ(through_file(dir + "/p.dump", [&](io::Sink& s) { lammps_dump(s, f); }), lammps_dump(f));
    // the rows as the one-row-at-a-time text they replace: the NaN D²min of particle 1
    EXPECT_NE(lammps_dump(f).find(" nan "), std::string::npos);
    EXPECT_EQ(csv.substr(0, csv.find('\n') + 1).find("d_damp_n") != std::string::npos, losses);
  }
  EXPECT_EQ(temporaries(dir), 0);
}

TEST(Sink, RowsOnTwoThreadsAreTheTextOfOne) {
  const auto row = [](std::size_t k, io::Sink& s) { s.print("{} {}\n", k, std::sqrt(static_cast<double>(k))); };
  const std::size_t n = 5 * io::kParallelRows + 17;  // several batches, the last one short
  const std::string one = io::text_of([&](io::Sink& s) { io::put_rows(s, n, 1, row); });
  EXPECT_EQ(io::text_of([&](io::Sink& s) { io::put_rows(s, n, 2, row); }), one);
  EXPECT_EQ(io::text_of([&](io::Sink& s) { io::put_rows(s, n, 3, row); }), one);
  const std::string dir = temp_dir("sink_rows");
  EXPECT_EQ(through_file(dir + "/rows.txt", [&](io::Sink& s) { io::put_rows(s, n, 2, row); }), one);

  // a row that throws on a worker thread: the exception comes back to the caller
  try {
    io::Sink s;
    io::put_rows(s, n, 2, [](std::size_t k, io::Sink& q) {
      if (k == 3 * io::kParallelRows + 5) throw std::runtime_error("row failed");
      q.print("{}\n", k);
    });
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "row failed");
  }

  // every writer that formats rows on threads: the same text as on one
  const Frame fr(30000);
  const SnapshotFrame f = fr.frame(true);
  ASSERT_GT(f.data.edges.size(), io::kParallelRows);
  for (const char* enc : {"ascii", "base64"}) {
    EXPECT_EQ(io::text_of([&](io::Sink& s) { particles_vtp(s, f, enc, 2); }), particles_vtp(f, enc)) << enc;
    EXPECT_EQ(io::text_of([&](io::Sink& s) { contacts_vtp(s, f, enc, 2); }), contacts_vtp(f, enc)) << enc;
  }
  EXPECT_EQ(io::text_of([&](io::Sink& s) { contacts_csv(s, f, 2); }), contacts_csv(f));
  EXPECT_EQ(io::text_of([&](io::Sink& s) { contacts_dump_local(s, f, 2); }), contacts_dump_local(f));
  EXPECT_EQ(io::text_of([&](io::Sink& s) { lammps_dump(s, f, 2); }), lammps_dump(f));
}

TEST(Sink, BinWriterModesAgree) {
  std::vector<double> v(200000);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::sqrt(static_cast<double>(k));
  const auto fill = [&](io::FieldWriter& w) {
    w.section("s");
    w.field("n", std::int64_t{7});
    w.field("v", v);
    w.field("name", std::string("pack"));
  };
  io::FieldWriter keep;
  fill(keep);
  io::FieldWriter count(io::BinWriter::counter());
  fill(count);
  EXPECT_EQ(count.raw().size(), keep.data().size());
  EXPECT_TRUE(count.data().empty());  // a counter keeps nothing

  const std::string dir = temp_dir("sink_bin");
  Fnv1a h;
  {
    io::AtomicFile f(dir + "/b.bin");
    io::FieldWriter pass(io::BinWriter(f.out(), h));
    fill(pass);
    EXPECT_EQ(pass.raw().size(), keep.data().size());
    f.commit();
  }
  EXPECT_EQ(read_text(dir + "/b.bin"), keep.data());
  Fnv1a whole;
  whole.add_string(keep.data());
  EXPECT_EQ(h.value(), whole.value());
}
