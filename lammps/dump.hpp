#pragma once
// Streaming reader of LAMMPS text dumps (dump custom / dump local), plain or gzip
// (dump_bytes.hpp reads both, exactly), one frame at a time, so memory is bounded by one frame however
// long the dump is. Every error names the file, the step and the line. A dump is trusted
// for nothing: only a regular file is opened (a FIFO or /dev/zero would never end), a line
// is at most max_line_length characters, a count or step is a whole integer ("1e18" is not
// 1), a box bound and every value of a row a finite number (an integer column's, such as an
// id, integer text: LAMMPS never writes "400.0" there), and at most max_blank_lines blank
// lines lie between frames. A NUL byte is no part of a text dump.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "lammps/dump_bytes.hpp"

namespace sfs::lammps {

struct DumpFrame {
  std::int64_t step = 0;
  std::int64_t rows = 0;          ///< atoms or entries in the frame
  double box[3][2] = {};          ///< lo, hi per axis
  std::string box_flags;          ///< the BOX BOUNDS line's boundary flags ("pp pp ff")
  std::vector<std::string> columns;
  /// The lines (1-based, in the file) of the header's values, for messages about them: the
  /// step's, the row count's, the first of the three box bounds', the boundary flags' and the
  /// columns'.
  std::int64_t step_line = 0, rows_line = 0, box_line = 0, flags_line = 0, columns_line = 0;
};

class DumpReader {
public:
  /// The longest line a dump of sfsreport's deck can have is a few hundred characters.
  static constexpr std::size_t max_line_length = 1 << 16;
  /// LAMMPS writes no blank line between frames; more than this many is no dump of it.
  static constexpr int max_blank_lines = 1000;

  /// rows_item: "ATOMS" (dump custom) or "ENTRIES" (dump local). integer_columns: the
  /// columns whose values are integer text (ids, types), as LAMMPS writes them.
  DumpReader(std::filesystem::path path, std::string rows_item, std::vector<std::string> integer_columns = {});
  ~DumpReader();  // = default, where DumpBytes is whole
  DumpReader(const DumpReader&) = delete;
  DumpReader& operator=(const DumpReader&) = delete;

  /// Reads the next frame's header; false at a clean end of file. A header cut short
  /// or malformed is a RuntimeError naming the file and line.
  bool next_frame(DumpFrame& f);
  /// Column index of `name` in the current frame; RuntimeError naming the file, step
  /// and the missing column.
  [[nodiscard]] std::size_t column(const std::string& name) const;
  /// Reads the next row of the current frame into values (one per column). A row cut
  /// short, a value that is not a finite number, or the end of file inside a frame is a
  /// RuntimeError.
  void read_row(std::vector<double>& values);
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  /// "FILE, step N, line L": where the reader is, for messages.
  [[nodiscard]] std::string where() const;
  /// A RuntimeError "LAMMPS dump FILE, step N, line L: what".
  [[noreturn]] void fail(const std::string& what) const;
  /// The same, naming another line of the frame (one of its header's, DumpFrame's *_line).
  [[noreturn]] void fail_at(std::int64_t line, const std::string& what) const;

private:
  bool getline(std::string& line);

  std::filesystem::path path_;
  std::string rows_item_;
  std::vector<std::string> integer_columns_;
  std::vector<char> integer_;  // per column of the frame: an integer column
  std::unique_ptr<DumpBytes> bytes_;
  std::int64_t line_ = 0, rows_left_ = 0, step_ = -1;
  DumpFrame frame_;
  std::vector<char> buf_;  // decompressed text; [pos_, end_) not yet read
  std::size_t pos_ = 0, end_ = 0;
};

/// The BOX BOUNDS line's boundary flags LAMMPS writes for the deck's box: "pp" per periodic
/// axis, "ff" per fixed one ("ff pp ff").
[[nodiscard]] std::string box_flags_of(const bool periodic[3]);

/// A box bound as the shortest text that reads back as the same double ("-1.9", not
/// "-1.8999999999999999"): two bounds that differ print differently, however little.
[[nodiscard]] std::string exact_bound(double v);

}  // namespace sfs::lammps
