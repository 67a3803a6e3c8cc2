#pragma once
// A dump's bytes, plain or gzip, read exactly. zlib's gz* layer is too forgiving for a file
// that is trusted for nothing: it ignores bytes after the end of the gzip stream (a dump with
// garbage appended read as whole) and hands lines on as C strings, so a NUL byte cut a line
// where it stood. Here the gzip members are inflated directly: one or more whole members
// (what `gzip` and `cat a.gz b.gz` write), and nothing after them; a member cut short, corrupt
// data or bytes after the last member are errors. A file that does not start with gzip's magic
// is read as it is.
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <vector>

namespace sfs::lammps {

class DumpBytes {
public:
  /// Opens the file (a RuntimeError naming it if it cannot be).
  explicit DumpBytes(const std::filesystem::path& path);
  ~DumpBytes();
  DumpBytes(const DumpBytes&) = delete;
  DumpBytes& operator=(const DumpBytes&) = delete;

  /// Up to n bytes of the text into out; 0 at its clean end. A RuntimeError saying what is
  /// wrong (without the file's name, which the caller adds) for a read error, a gzip stream
  /// cut short or corrupt, or bytes after its end.
  std::size_t read(char* out, std::size_t n);

  /// Whether the file is gzip.
  [[nodiscard]] bool gzip() const { return gzip_; }

private:
  bool fill();  // more compressed input; false at the end of the file

  std::FILE* file_ = nullptr;
  bool gzip_ = false, in_member_ = false, ended_ = false;
  std::vector<unsigned char> in_;
  std::size_t in_pos_ = 0, in_end_ = 0;
  struct Inflater;
  std::unique_ptr<Inflater> z_;
};

}  // namespace sfs::lammps
