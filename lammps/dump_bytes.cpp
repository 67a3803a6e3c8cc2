#include "lammps/dump_bytes.hpp"

#include <zlib.h>

#include <cerrno>
#include <cstring>

#include "core/errors.hpp"

namespace sfs::lammps {

struct DumpBytes::Inflater {
  z_stream zs{};
  bool ready = false;
  ~Inflater() {
    if (ready) inflateEnd(&zs);
  }
};

DumpBytes::DumpBytes(const std::filesystem::path& path) : in_(1 << 18), z_(std::make_unique<Inflater>()) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw RuntimeError("cannot open LAMMPS dump " + path.string() + ": " + std::strerror(errno));
  fill();
  gzip_ = in_end_ >= 2 && in_[0] == 0x1f && in_[1] == 0x8b;
  if (gzip_) {
    if (inflateInit2(&z_->zs, 15 + 16) != Z_OK) throw RuntimeError("zlib cannot start inflating");  // gzip only
    z_->ready = true;
    in_member_ = true;
  }
}

DumpBytes::~DumpBytes() {
  if (file_) std::fclose(file_);
}

bool DumpBytes::fill() {
  // Keeps what is not consumed yet at the front.
  if (in_pos_ > 0) {
    std::memmove(in_.data(), in_.data() + in_pos_, in_end_ - in_pos_);
    in_end_ -= in_pos_, in_pos_ = 0;
  }
  if (in_end_ == in_.size()) return true;
  const std::size_t got = std::fread(in_.data() + in_end_, 1, in_.size() - in_end_, file_);
  if (got == 0 && std::ferror(file_)) throw RuntimeError(std::string("read error: ") + std::strerror(errno));
  in_end_ += got;
  return got > 0;
}

std::size_t DumpBytes::read(char* out, std::size_t n) {
  if (ended_ || n == 0) return 0;
  if (!gzip_) {
    std::size_t done = 0;
    while (done < n) {
      if (in_pos_ == in_end_ && !fill()) break;
      const std::size_t take = std::min(n - done, in_end_ - in_pos_);
      std::memcpy(out + done, in_.data() + in_pos_, take);
      in_pos_ += take, done += take;
    }
    if (done == 0) ended_ = true;
    return done;
  }
  auto& zs = z_->zs;
  while (true) {
    if (!in_member_) {
      // Between members: the end of the file, or another member's magic, or garbage.
      if (in_end_ - in_pos_ < 2) fill();
      if (in_pos_ == in_end_) return ended_ = true, 0;
      if (in_end_ - in_pos_ < 2 || in_[in_pos_] != 0x1f || in_[in_pos_ + 1] != 0x8b)
        throw RuntimeError("bytes after the end of the gzip stream: not a dump LAMMPS wrote (garbage appended?)");
      if (inflateReset(&zs) != Z_OK) throw RuntimeError("zlib cannot restart inflating");
      in_member_ = true;
    }
    if (in_pos_ == in_end_ && !fill()) throw RuntimeError("the gzip stream is truncated");
    zs.next_in = in_.data() + in_pos_;
    zs.avail_in = static_cast<uInt>(in_end_ - in_pos_);
    zs.next_out = reinterpret_cast<Bytef*>(out);
    zs.avail_out = static_cast<uInt>(std::min<std::size_t>(n, 1u << 30));
    const int r = inflate(&zs, Z_NO_FLUSH);
    in_pos_ = in_end_ - zs.avail_in;
    const std::size_t produced = static_cast<std::size_t>(reinterpret_cast<char*>(zs.next_out) - out);
    if (r == Z_STREAM_END) in_member_ = false;
    else if (r != Z_OK && r != Z_BUF_ERROR)
      throw RuntimeError(std::string("corrupt gzip data: ") + (zs.msg ? zs.msg : "inflate failed"));
    if (produced > 0) return produced;
  }
}

}  // namespace sfs::lammps
