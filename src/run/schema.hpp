#pragma once
// An output file's columns as one table (docs/outputs.md): each column is one entry with
// its name, unit, meaning, how it is computed, and the accessor that produces its value
// from a row. The CSV header, every row, the column tables of docs/outputs.md and the
// readers (which find columns by name in the file's header) all come from that table, so
// no list of columns is kept anywhere else.
#include <cstdint>
#include <functional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace wetdem::run {

/// One value of a row: a number, a whole number, a word or (summary.json) a yes/no. The
/// text of a CSV cell is io::num() for numbers (shortest round trip, "nan"), decimal for
/// whole numbers.
using Cell = std::variant<double, std::int64_t, std::string, bool>;
std::string cell_text(const Cell& c);
/// The value as a number (whole numbers converted; words NaN).
double cell_number(const Cell& c);

template <class Row>
struct Column {
  std::string name, unit, meaning, how, paper;
  std::function<Cell(const Row&)> get;
  /// Parse a CSV field back into the row (the readers); empty: not read back.
  std::function<void(Row&, const std::string&)> set;
  /// The column says which row this is (cycle, phase, ...), not a measured quantity:
  /// summary.json and sweep.csv do not average it.
  bool identifies = false;
  /// summary.json: whether the field is written for this row (empty: always).
  std::function<bool(const Row&)> present;
  /// What a run must have for the column to be written (a set of capability bits, see
  /// output_schemas.hpp; 0: every run), so that no file has a column that is NaN by
  /// construction; `scope` says in words which runs have it (docs/outputs.md).
  unsigned needs = 0;
  std::string scope;
};

/// Field parsers of the readers (strict enough for files wetdem wrote).
double parse_real(const std::string& s);
std::int64_t parse_int(const std::string& s);

/// A column computed by `get`.
template <class Row, class F>
Column<Row> computed(std::string name, std::string unit, std::string meaning, std::string how, F get,
                     std::string paper = "") {
  Column<Row> c{
      std::move(name), std::move(unit), std::move(meaning), std::move(how), std::move(paper), {}, {}, false, {}, 0, {}};
  c.get = [get](const Row& r) -> Cell { return get(r); };
  return c;
}

/// A column that is a member of the row: written and read back.
template <class Row, class T>
Column<Row> member(std::string name, std::string unit, std::string meaning, std::string how, T Row::*m,
                   std::string paper = "") {
  Column<Row> c{
      std::move(name), std::move(unit), std::move(meaning), std::move(how), std::move(paper), {}, {}, false, {}, 0, {}};
  c.get = [m](const Row& r) -> Cell { return r.*m; };
  if constexpr (std::is_same_v<T, double>)
    c.set = [m](Row& r, const std::string& s) { r.*m = parse_real(s); };
  else if constexpr (std::is_same_v<T, std::int64_t>)
    c.set = [m](Row& r, const std::string& s) { r.*m = parse_int(s); };
  else
    c.set = [m](Row& r, const std::string& s) { r.*m = s; };
  return c;
}

/// A column written only when `when(row)` holds (summary.json's optional fields).
template <class Row, class F>
Column<Row> only_if(Column<Row> c, F when) {
  c.present = when;
  return c;
}

/// A column written only by runs with all the capabilities `needs`, `scope` in words.
template <class Row>
Column<Row> needing(Column<Row> c, unsigned needs, std::string scope) {
  c.needs = needs;
  c.scope = std::move(scope);
  return c;
}

template <class Row>
Column<Row> identifying(Column<Row> c) {
  c.identifies = true;
  return c;
}

/// The Markdown table of columns (docs/outputs.md) from plain column descriptions.
struct ColumnDoc {
  std::string name, unit, meaning, how, paper;
  std::string scope;  ///< which runs have it (empty: every run)
};
/// `first`: the heading of the name column ("column", "field"). When a column has a
/// scope, the table has a column "written by" (empty scope: "every run").
std::string markdown_table(const std::vector<ColumnDoc>& cols, const std::string& first = "column");
/// Split a CSV line at commas (wetdem's files never quote).
std::vector<std::string> split_csv_line(const std::string& line);

template <class Row>
class Schema {
 public:
  Schema(std::string file, std::vector<Column<Row>> cols) : file_(std::move(file)), cols_(std::move(cols)) {}
  const std::string& file() const { return file_; }
  /// The columns of a run with the capabilities `have` (Column::needs), in order.
  Schema subset(unsigned have) const {
    std::vector<Column<Row>> c;
    for (const auto& col : cols_)
      if ((col.needs & ~have) == 0) c.push_back(col);
    return Schema(file_, std::move(c));
  }
  /// The columns named in `names` (a file's header), in that order; names it does not
  /// know are left out.
  Schema select(const std::vector<std::string>& names) const {
    std::vector<Column<Row>> c;
    for (const auto& n : names)
      if (const Column<Row>* col = find(n)) c.push_back(*col);
    return Schema(file_, std::move(c));
  }
  const std::vector<Column<Row>>& columns() const { return cols_; }
  std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& c : cols_) n.push_back(c.name);
    return n;
  }
  const Column<Row>* find(const std::string& name) const {
    for (const auto& c : cols_)
      if (c.name == name) return &c;
    return nullptr;
  }
  std::string header() const {
    std::string s;
    for (std::size_t k = 0; k < cols_.size(); ++k) s += (k ? "," : "") + cols_[k].name;
    return s + "\n";
  }
  std::string row(const Row& r) const {
    std::string s;
    for (std::size_t k = 0; k < cols_.size(); ++k) {
      if (k) s += ',';
      s += cell_text(cols_[k].get(r));
    }
    return s + "\n";
  }
  std::vector<ColumnDoc> docs(const std::string& prefix = "") const {
    std::vector<ColumnDoc> d;
    for (const auto& c : cols_) d.push_back({prefix + c.name, c.unit, c.meaning, c.how, c.paper, c.scope});
    return d;
  }
  std::string markdown() const { return markdown_table(docs()); }
  /// The rows of CSV text written with this schema, columns found by name in its header
  /// (columns the reader knows but the file lacks keep the row's defaults). Lines with
  /// another number of fields than the header (a half-written last line) are skipped.
  std::vector<Row> read(const std::string& text) const {
    std::vector<Row> out;
    std::size_t a = 0;
    auto next_line = [&](std::string& line) {
      if (a >= text.size()) return false;
      std::size_t b = text.find('\n', a);
      if (b == std::string::npos) b = text.size();
      line = text.substr(a, b - a);
      a = b + 1;
      return true;
    };
    std::string line;
    if (!next_line(line)) return out;
    const std::vector<std::string> head = split_csv_line(line);
    std::vector<const Column<Row>*> by_pos;
    for (const auto& h : head) by_pos.push_back(find(h));
    while (next_line(line)) {
      const std::vector<std::string> f = split_csv_line(line);
      if (f.size() != head.size()) continue;
      Row r{};
      for (std::size_t k = 0; k < f.size(); ++k)
        if (by_pos[k] && by_pos[k]->set) by_pos[k]->set(r, f[k]);
      out.push_back(r);
    }
    return out;
  }

 private:
  std::string file_;
  std::vector<Column<Row>> cols_;
};

}  // namespace wetdem::run
