// GSD trajectory writer (see gsd.hpp), after the GSD file layer specification 2.0: a
// 256-byte header, a name list (0-separated names, in 64-byte blocks), an index of 32-byte
// entries sorted by frame then name id (the first entry with location 0 ends it), and the
// data chunks. A full index is copied into a larger block at the end of the file, and
// the header is rewritten to point at it.
#include "io/gsd.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <unistd.h>

#include "core/error.hpp"
#include "io/snapshot.hpp"

namespace wetdem {

static_assert(std::endian::native == std::endian::little, "the GSD writer stores little-endian values");

namespace {

constexpr std::uint64_t kMagic = 0x65DF65DF65DF65DFULL;
constexpr std::uint32_t version(unsigned major, unsigned minor) {
  return (major << 16) | minor;
}
constexpr std::size_t kHeader = 256, kEntry = 32, kNameBlock = 64;
constexpr std::uint64_t kInitialIndex = 4096;

enum Type : std::uint8_t { u8 = 1, u32 = 3, u64 = 4, i8 = 5, f32 = 9, f64 = 10 };
std::size_t type_size(std::uint8_t t) {
  switch (t) {
    case 1:
    case 5:
      return 1;
    case 2:
    case 6:
      return 2;
    case 3:
    case 7:
    case 9:
      return 4;
    case 4:
    case 8:
    case 10:
      return 8;
    default:
      return 0;
  }
}

/// One chunk of a frame before it is written.
struct Chunk {
  std::string name;
  std::uint8_t type;
  std::uint64_t n;
  std::uint32_t m;
  std::string bytes;
};

template <class T>
Chunk chunk(std::string name, std::uint8_t type, std::uint64_t n, std::uint32_t m, const std::vector<T>& v) {
  Chunk c{std::move(name), type, n, m, std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T))};
  return c;
}

void put(char* at, const void* v, std::size_t n) {
  std::memcpy(at, v, n);
}

std::string encode_entry(const GsdWriter::Entry& e) {
  std::string s(kEntry, '\0');
  put(s.data(), &e.frame, 8);
  put(s.data() + 8, &e.n, 8);
  put(s.data() + 16, &e.location, 8);
  put(s.data() + 24, &e.m, 4);
  put(s.data() + 28, &e.id, 2);
  put(s.data() + 30, &e.type, 1);
  put(s.data() + 31, &e.flags, 1);
  return s;
}

GsdWriter::Entry decode_entry(const char* s) {
  GsdWriter::Entry e;
  std::memcpy(&e.frame, s, 8);
  std::memcpy(&e.n, s + 8, 8);
  std::memcpy(&e.location, s + 16, 8);
  std::memcpy(&e.m, s + 24, 4);
  std::memcpy(&e.id, s + 28, 2);
  std::memcpy(&e.type, s + 30, 1);
  std::memcpy(&e.flags, s + 31, 1);
  return e;
}

std::string read_at(int fd, std::size_t n, std::uint64_t at, const std::string& path) {
  std::string s(n, '\0');
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::pread(fd, s.data() + got, n - got, static_cast<off_t>(at + got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0)
      throw RuntimeError(fmt::format(
          "cannot reopen {} to continue it: it ends early (a damaged GSD file?); remove it or set output.gsd = false",
          path));
    got += static_cast<std::size_t>(r);
  }
  return s;
}

/// All chunks of one frame, in the order of their names (the index wants them sorted by id).
std::vector<Chunk> frame_chunks(const SnapshotFrame& f, const std::string& path) {
  const Particles& p = f.p;
  const std::size_t n = p.size();
  const FrameBox b = frame_box(p, f.dom);
  const double cx = 0.5 * (b.xlo + b.xhi), cy = 0.5 * (b.ylo + b.yhi);
  std::vector<float> pos(3 * n, 0.0f), vel(3 * n, 0.0f), mass(n), dia(n);
  std::vector<std::uint32_t> typeid_(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto r = static_cast<std::size_t>(p.id[k]);
    if (r >= n)
      throw RuntimeError(
          fmt::format("cannot write {}: particle id {} is not below the particle count {}", path, p.id[k], n));
    pos[3 * r] = static_cast<float>(p.x[k] - cx);
    pos[3 * r + 1] = static_cast<float>(p.y[k] - cy);
    vel[3 * r] = static_cast<float>(p.vx[k]);
    vel[3 * r + 1] = static_cast<float>(p.vy[k]);
    mass[r] = static_cast<float>(p.m[k]);
    dia[r] = static_cast<float>(p.d[k]);
    typeid_[r] = static_cast<std::uint32_t>(p.group[k]);
  }
  const std::vector<std::string> types{group_name(Group::system), group_name(Group::fixed), group_name(Group::driven)};
  std::size_t width = 1;
  for (const auto& t : types) width = std::max(width, t.size() + 1);
  std::vector<char> type_bytes(types.size() * width, '\0');
  for (std::size_t k = 0; k < types.size(); ++k)
    std::copy(types[k].begin(), types[k].end(), type_bytes.begin() + static_cast<std::ptrdiff_t>(k * width));

  std::vector<Chunk> c;
  c.push_back(chunk("configuration/step", u64, 1, 1, std::vector<std::uint64_t>{static_cast<std::uint64_t>(f.step)}));
  c.push_back(chunk("configuration/dimensions", u8, 1, 1, std::vector<std::uint8_t>{2}));
  c.push_back(chunk("configuration/box", f32, 6, 1,
                    std::vector<float>{static_cast<float>(b.xhi - b.xlo), static_cast<float>(b.yhi - b.ylo), 0.0f, 0.0f,
                                       0.0f, 0.0f}));
  c.push_back(chunk("particles/N", u32, 1, 1, std::vector<std::uint32_t>{static_cast<std::uint32_t>(n)}));
  c.push_back(chunk("particles/types", i8, types.size(), static_cast<std::uint32_t>(width), type_bytes));
  c.push_back(chunk("particles/typeid", u32, n, 1, typeid_));
  c.push_back(chunk("particles/mass", f32, n, 1, mass));
  c.push_back(chunk("particles/diameter", f32, n, 1, dia));
  c.push_back(chunk("particles/position", f32, n, 3, pos));
  c.push_back(chunk("particles/velocity", f32, n, 3, vel));
  c.push_back(chunk("log/wetdem/t", f64, 1, 1, std::vector<double>{f.time}));
  c.push_back(chunk("log/wetdem/box_origin", f64, 2, 1, std::vector<double>{cx, cy}));
  for (const auto& o : f.observables)
    c.push_back(chunk("log/wetdem/" + o.name, f64, 1, 1, std::vector<double>{o.value}));
  if (f.data.losses)  // output.dissipation: the particles' shares of the losses, in id order
    for (std::size_t l = 0; l < kLossColumns.size(); ++l) {
      std::vector<double> v(n);
      for (std::size_t k = 0; k < n; ++k) v[static_cast<std::size_t>(p.id[k])] = f.data.loss[l][k];
      c.push_back(chunk(std::string("log/particles/") + kLossColumns[l], f64, n, 1, v));
    }
  return c;
}

}  // namespace

GsdWriter::~GsdWriter() {
  try {
    close();
  } catch (...) {
  }
}

void GsdWriter::pwrite_all(const void* data, std::size_t n, std::uint64_t at, const char* what) {
  const char* p = static_cast<const char*>(data);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pwrite(fd_, p + done, n - done, static_cast<off_t>(at + done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw RuntimeError(fmt::format("cannot write {} ({}): {}", path_, what, std::strerror(errno)));
    done += static_cast<std::size_t>(r);
  }
}

void GsdWriter::write_header() {
  char h[kHeader] = {};
  const std::uint64_t magic = kMagic;
  const std::uint32_t schema_version = version(1, 4), gsd_version = version(2, 0);
  put(h, &magic, 8);
  put(h + 8, &index_location_, 8);
  put(h + 16, &index_capacity_, 8);
  put(h + 24, &namelist_location_, 8);
  put(h + 32, &namelist_blocks_, 8);
  put(h + 40, &schema_version, 4);
  put(h + 44, &gsd_version, 4);
  std::strncpy(h + 48, "wetdem", 63);
  std::strncpy(h + 112, "hoomd", 63);
  pwrite_all(h, kHeader, 0, "the header");
}

void GsdWriter::open(const std::string& path, bool resume, std::int64_t frames) {
  close();
  path_ = path;
  names_.clear();
  index_.clear();
  frames_ = 0;
  const bool reopen = resume && frames > 0 && std::filesystem::exists(path);
  fd_ = ::open(path.c_str(), reopen ? O_RDWR | O_CLOEXEC : O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw RuntimeError(fmt::format("cannot {} {}: {}", reopen ? "reopen" : "create", path, std::strerror(errno)));
  if (!reopen) {
    end_ = 0;  // the layout is made at the first frame, when the names are known
    return;
  }
  // a resumed run: keep the first `frames` frames
  const std::string h = read_at(fd_, kHeader, 0, path);
  std::uint64_t magic = 0;
  std::uint32_t gsd_version = 0;
  std::memcpy(&magic, h.data(), 8);
  std::memcpy(&index_location_, h.data() + 8, 8);
  std::memcpy(&index_capacity_, h.data() + 16, 8);
  std::memcpy(&namelist_location_, h.data() + 24, 8);
  std::memcpy(&namelist_blocks_, h.data() + 32, 8);
  std::memcpy(&gsd_version, h.data() + 44, 4);
  if (magic != kMagic || gsd_version >> 16 != 2 || std::string(h.data() + 112) != "hoomd" || index_capacity_ == 0)
    throw RuntimeError(fmt::format(
        "{}: not the GSD trajectory of this run (not a GSD 2 file of schema hoomd); remove it to start it again",
        path));
  const std::string nl = read_at(fd_, namelist_blocks_ * kNameBlock, namelist_location_, path);
  for (std::size_t a = 0; a < nl.size() && nl[a] != '\0';) {
    const std::size_t b = nl.find('\0', a);
    names_.push_back(nl.substr(a, b - a));
    a = b + 1;
  }
  const std::string ix = read_at(fd_, index_capacity_ * kEntry, index_location_, path);
  std::size_t used = 0;
  for (; used < index_capacity_; ++used) {
    const Entry e = decode_entry(ix.data() + used * kEntry);
    if (e.location == 0) break;
    if (e.frame < static_cast<std::uint64_t>(frames)) index_.push_back(e);
  }
  const std::uint64_t in_file = index_.empty() ? 0 : index_.back().frame + 1;
  if (in_file < static_cast<std::uint64_t>(frames))
    throw RuntimeError(
        fmt::format("cannot continue {}: it has {} complete frames, the checkpoint counts {}; remove it (a resumed run "
                    "then starts a new one) or set output.gsd = false",
                    path, in_file, frames));
  const std::size_t dropped = used - index_.size();
  if (dropped > 0) {
    const std::string zeros(dropped * kEntry, '\0');
    pwrite_all(zeros.data(), zeros.size(), index_location_ + index_.size() * kEntry, "the index");
  }
  end_ = std::max<std::uint64_t>(
      {kHeader, namelist_location_ + namelist_blocks_ * kNameBlock, index_location_ + index_capacity_ * kEntry});
  for (const Entry& e : index_)
    end_ = std::max<std::uint64_t>(end_, static_cast<std::uint64_t>(e.location) + e.n * e.m * type_size(e.type));
  if (::ftruncate(fd_, static_cast<off_t>(end_)) != 0)
    throw RuntimeError(fmt::format("cannot cut {} back to frame {}: {}", path, frames, std::strerror(errno)));
  frames_ = static_cast<std::uint64_t>(frames);
}

void GsdWriter::create(const std::vector<std::string>& names) {
  names_ = names;
  std::string nl;
  for (const auto& s : names) nl += s + '\0';
  nl.resize((nl.size() / kNameBlock + 1) * kNameBlock, '\0');  // at least one 0 after the last name
  namelist_location_ = kHeader;
  namelist_blocks_ = nl.size() / kNameBlock;
  index_location_ = namelist_location_ + nl.size();
  index_capacity_ = kInitialIndex;
  pwrite_all(nl.data(), nl.size(), namelist_location_, "the name list");
  const std::string zeros(index_capacity_ * kEntry, '\0');
  pwrite_all(zeros.data(), zeros.size(), index_location_, "the index");
  end_ = index_location_ + zeros.size();
  write_header();
}

void GsdWriter::write(const SnapshotFrame& f) {
  if (fd_ < 0) return;
  const std::vector<Chunk> chunks = frame_chunks(f, path_);
  std::vector<std::string> names;
  for (const auto& c : chunks) names.push_back(c.name);
  if (end_ == 0)
    create(names);
  else if (names != names_)
    throw RuntimeError(fmt::format(
        "{}: not the GSD trajectory of this run (its chunk names differ); remove it to start it again", path_));
  // the data first, then the index entries that make the frame visible
  std::string data;
  std::vector<Entry> add;
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    const Chunk& c = chunks[k];
    add.push_back(Entry{frames_, c.n, static_cast<std::int64_t>(end_ + data.size()), c.m, static_cast<std::uint16_t>(k),
                        c.type, 0});
    data += c.bytes;
  }
  pwrite_all(data.data(), data.size(), end_, "a frame");
  end_ += data.size();
  std::string entries;
  for (const Entry& e : add) entries += encode_entry(e);
  if (index_.size() + add.size() <= index_capacity_) {
    pwrite_all(entries.data(), entries.size(), index_location_ + index_.size() * kEntry, "the index");
  } else {
    // a larger index at the end of the file; the header points to it once it is complete
    const std::uint64_t cap = std::max<std::uint64_t>(2 * index_capacity_, index_.size() + add.size());
    std::string block;
    for (const Entry& e : index_) block += encode_entry(e);
    block += entries;
    block.resize(cap * kEntry, '\0');
    pwrite_all(block.data(), block.size(), end_, "the index");
    index_location_ = end_;
    index_capacity_ = cap;
    end_ += block.size();
    write_header();
  }
  index_.insert(index_.end(), add.begin(), add.end());
  ++frames_;
}

void GsdWriter::flush() {
  if (fd_ >= 0 && ::fsync(fd_) != 0)
    throw RuntimeError(fmt::format("cannot write {} (flush): {}", path_, std::strerror(errno)));
}

void GsdWriter::close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw RuntimeError(fmt::format("cannot write {} (close): {}", path_, std::strerror(errno)));
}

}  // namespace wetdem
