#include "lammps/dump.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "core/errors.hpp"

namespace sfs::lammps {

DumpReader::DumpReader(std::filesystem::path path, std::string rows_item, std::vector<std::string> integer_columns)
    : path_(std::move(path)), rows_item_(std::move(rows_item)), integer_columns_(std::move(integer_columns)), buf_(1 << 18) {
  // Checked before it is opened: opening a FIFO blocks until a writer comes.
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path_, ec))
    throw RuntimeError("LAMMPS dump " + path_.string() + " is not a regular file (a FIFO or a device could never end); "
                       "give the dump LAMMPS wrote");
  bytes_ = std::make_unique<DumpBytes>(path_);
}

DumpReader::~DumpReader() = default;

std::string DumpReader::where() const {
  return path_.string() + (step_ >= 0 ? ", step " + std::to_string(step_) : std::string()) + ", line " +
         std::to_string(line_);
}

void DumpReader::fail(const std::string& what) const { throw RuntimeError("LAMMPS dump " + where() + ": " + what); }

void DumpReader::fail_at(std::int64_t line, const std::string& what) const {
  throw RuntimeError("LAMMPS dump " + path_.string() + (step_ >= 0 ? ", step " + std::to_string(step_) : std::string()) + ", line " +
                     std::to_string(line) + ": " + what);
}

bool DumpReader::getline(std::string& line) {
  line.clear();
  while (true) {
    if (pos_ == end_) {
      try {
        end_ = bytes_->read(buf_.data(), buf_.size()), pos_ = 0;
      } catch (const RuntimeError& e) {
        ++line_;
        fail(e.what());
      }
      if (end_ == 0) {
        if (line.empty()) return false;
        break;  // last line without a newline
      }
    }
    const char* from = buf_.data() + pos_;
    const auto* nl = static_cast<const char*>(std::memchr(from, '\n', end_ - pos_));
    const std::size_t take = nl ? static_cast<std::size_t>(nl - from) : end_ - pos_;
    line.append(from, take);
    pos_ += take + (nl ? 1 : 0);
    // Checked for every piece, the last one included: a line that ends in its second buffer
    // was let through up to twice the bound (the seventh review's 6.21).
    if (line.size() > max_line_length) {
      ++line_;
      fail("a line longer than " + std::to_string(max_line_length) + " characters: not a LAMMPS text dump");
    }
    if (nl) break;
  }
  ++line_;
  if (line.find('\0') != std::string::npos) fail("a NUL byte in the line: not a LAMMPS text dump");
  // A dump copied through another system may end its lines in CR LF: the same line.
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return true;
}

bool DumpReader::next_frame(DumpFrame& f) {
  if (rows_left_ > 0) fail(std::to_string(rows_left_) + " rows of the frame left unread");
  std::string line;
  // Skip blank lines between frames (LAMMPS writes none; a few are tolerated, an endless run of
  // them is no dump and would never end); the end of the file may only come here.
  for (int blank = 0;; ++blank) {
    if (blank > max_blank_lines)
      fail("more than " + std::to_string(max_blank_lines) + " blank lines between frames: not a LAMMPS text dump");
    if (!getline(line)) return false;
    if (line.find_first_not_of(" \t\r") != std::string::npos) break;
  }
  // A header line is `head` and nothing else ("ITEM: TIMESTEPX" is not one), or `head`, a
  // space and its arguments (the box's flags, the columns): what follows is returned.
  const auto expect = [&](const std::string& head, bool arguments = false) -> std::string {
    std::string l = line;
    while (!l.empty() && (l.back() == ' ' || l.back() == '\t' || l.back() == '\r')) l.pop_back();
    if (l == head) return {};
    if (arguments && l.rfind(head + " ", 0) == 0) return l.substr(head.size() + 1);
    fail("expected '" + head + "', found '" + line.substr(0, 60) + "'");
  };
  const auto next = [&](const char* what) {
    if (!getline(line)) fail(std::string("the file ends inside a frame header (") + what + ")");
  };
  // A whole integer and nothing else: strtoll alone reads "1e18" as 1.
  const auto integer = [&](const std::string& s) -> std::int64_t {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    while (end && (*end == ' ' || *end == '\t' || *end == '\r')) ++end;
    if (end == s.c_str() || *end != '\0') fail("not an integer: '" + s.substr(0, 40) + "'");
    if (errno == ERANGE) fail("the integer '" + s.substr(0, 40) + "' is out of range (past 64 bits)");
    if (errno) fail("not an integer: '" + s.substr(0, 40) + "'");
    return v;
  };
  expect("ITEM: TIMESTEP");
  next("timestep");
  frame_ = DumpFrame{};
  frame_.step = integer(line);
  frame_.step_line = line_;
  step_ = frame_.step;
  next("count");
  expect("ITEM: NUMBER OF " + rows_item_);
  next("count");
  frame_.rows = integer(line);
  frame_.rows_line = line_;
  if (frame_.rows < 0) fail("negative row count");
  next("box");
  frame_.box_flags = expect("ITEM: BOX BOUNDS", true);
  frame_.flags_line = line_;
  frame_.box_line = line_ + 1;
  for (auto& axis : frame_.box) {
    next("box bounds");
    const char* p = line.c_str();
    for (double& bound : axis) {
      char* end = nullptr;
      bound = std::strtod(p, &end);
      if (end == p || !std::isfinite(bound)) fail("box bounds '" + line.substr(0, 60) + "' are not two finite numbers");
      p = end;
    }
    while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
    if (*p != '\0' || !(axis[0] < axis[1])) fail("box bounds '" + line.substr(0, 60) + "' are not two increasing numbers");
  }
  next("columns");
  frame_.columns_line = line_;
  (void)expect("ITEM: " + rows_item_, true);
  std::size_t pos = std::string("ITEM: ").size() + rows_item_.size();
  while (pos < line.size()) {
    const auto b = line.find_first_not_of(' ', pos);
    if (b == std::string::npos) break;
    const auto e = line.find(' ', b);
    frame_.columns.push_back(line.substr(b, e == std::string::npos ? std::string::npos : e - b));
    pos = e == std::string::npos ? line.size() : e;
  }
  if (frame_.columns.empty()) fail("no columns named");
  integer_.assign(frame_.columns.size(), 0);
  for (std::size_t k = 0; k < frame_.columns.size(); ++k)
    for (const auto& name : integer_columns_) integer_[k] = integer_[k] || frame_.columns[k] == name;
  rows_left_ = frame_.rows;
  f = frame_;
  return true;
}

std::size_t DumpReader::column(const std::string& name) const {
  for (std::size_t k = 0; k < frame_.columns.size(); ++k)
    if (frame_.columns[k] == name) return k;
  fail("no column '" + name + "' (this dump was not written by an sfsreport deck?)");
}

void DumpReader::read_row(std::vector<double>& values) {
  if (rows_left_ <= 0) fail("read past the frame's rows");
  std::string line;
  if (!getline(line))
    fail("truncated: the file ends with " + std::to_string(rows_left_) + " of " + std::to_string(frame_.rows) +
         " rows of the frame missing");
  if (line.rfind("ITEM:", 0) == 0) fail("the frame has fewer rows than its header's " + std::to_string(frame_.rows));
  values.resize(frame_.columns.size());
  const char* p = line.c_str();
  for (std::size_t k = 0; k < values.size(); ++k) {
    while (*p == ' ' || *p == '\t') ++p;
    if (*p == '\0' || *p == '\r')
      fail("row has " + std::to_string(k) + " of " + std::to_string(values.size()) + " numbers: '" + line.substr(0, 60) + "'");
    // A value is a whole word: strtod would read "0.1.2" as 0.1 and then .2 as the next column.
    const char* word_end = p;
    while (*word_end && *word_end != ' ' && *word_end != '\t' && *word_end != '\r') ++word_end;
    const std::string word(p, static_cast<std::size_t>(word_end - p));
    char* end = nullptr;
    values[k] = std::strtod(p, &end);
    if (end != word_end)
      fail("column " + frame_.columns[k] + " is not a number ('" + word.substr(0, 40) + "')");
    if (!std::isfinite(values[k])) fail("column " + frame_.columns[k] + " is not a finite number ('" + word.substr(0, 40) + "')");
    if (integer_[k] && word.find_first_not_of("0123456789", word[0] == '-' ? 1 : 0) != std::string::npos)
      fail("column " + frame_.columns[k] + " is not integer text ('" + word.substr(0, 40) + "'), as LAMMPS writes it");
    p = end;
  }
  while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
  if (*p != '\0') fail("row has more than " + std::to_string(values.size()) + " columns: '" + line.substr(0, 60) + "'");
  --rows_left_;
}

std::string box_flags_of(const bool periodic[3]) {
  std::string flags;
  for (int a = 0; a < 3; ++a) flags += std::string(a ? " " : "") + (periodic[a] ? "pp" : "ff");
  return flags;
}

std::string exact_bound(double v) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::string(text, end);
}

}  // namespace sfs::lammps
