#include "core/atomic_file.hpp"

#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "core/errors.hpp"
#include "core/log.hpp"
#include "core/folder_kind.hpp"
#include "core/folder_links.hpp"

namespace sfs {

namespace fs = std::filesystem;

AtomicFile::AtomicFile(fs::path target) : target_(std::move(target)) {
  // Hidden, unique per process: two concurrent writers never share a temporary.
  // (Appended piece by piece: GCC 12 warns, wrongly, on "." + std::string&& [-Wrestrict].)
  std::string name = ".";
  name += target_.filename().string();
  name += ".tmp.";
  name += std::to_string(::getpid());
  temp_ = target_.parent_path() / name;
  std::error_code ec;
  // The file's own folder is made when missing (a stamp's .stamps/, a staged figures/), never
  // the folders above it: a run folder moved away while a command writes into it is not made
  // again, empty, at its old path (the eighth review's 10.16).
  const fs::path folder = target_.parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec)) {
    if (!folder.parent_path().empty() && !fs::is_directory(folder.parent_path(), ec))
      throw RuntimeError("cannot write '" + target_.string() + "': the folder '" + folder.parent_path().string() +
                         "' is not there (moved or removed while this command ran?)");
    fs::create_directory(folder, ec);
    if (ec) throw RuntimeError("cannot create the folder of '" + target_.string() + "': " + ec.message());
  }
  // A file or link already there under this process's temporary name is no writer's: it goes,
  // so that the write cannot follow a link planted at that name.
  fs::remove_all(temp_, ec);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(temp_, ec);
  }
}

void AtomicFile::commit() {
  std::error_code ec;
  fs::rename(temp_, target_, ec);
  if (ec)
    throw RuntimeError("cannot move '" + temp_.string() + "' into place as '" + target_.string() +
                       "': " + ec.message());
  committed_ = true;
}

bool is_folder_of_its_own(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(fs::symlink_status(dir / ".lock", ec)) || fs::exists(fs::symlink_status(dir / folder_kind_file, ec))) return true;
  const FolderKind k = read_folder_kind(dir);
  return k != FolderKind::absent && k != FolderKind::foreign;
}

bool is_temporary_name(const fs::path& p) {
  const std::string n = p.filename().string();
  const auto at = n.rfind(".tmp.");
  if (n.size() < 7 || n[0] != '.' || at == std::string::npos || at == 0) return false;
  const std::string pid = n.substr(at + 5);
  return !pid.empty() && pid.find_first_not_of("0123456789") == std::string::npos;
}

bool is_staging_name(const fs::path& p) {
  const std::string n = p.filename().string();
  if (!is_temporary_name(p)) return false;
  const std::string stage = n.substr(1, n.rfind(".tmp.") - 1);
  for (const char* s : staging_stages)
    if (stage == s) return true;
  return false;
}

namespace {
/// A staging folder killed before its marker was in: empty, or holding only the marker's own
/// temporaries (write_text_atomic's). Nothing of anyone's is lost with it.
bool half_made_staging(const fs::path& folder) {
  const std::string marker_temp = "." + std::string(staging_marker) + ".tmp.";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(folder, ec))
    if (!e.is_regular_file(ec) || e.is_symlink(ec) || !e.path().filename().string().starts_with(marker_temp)) return false;
  return !ec;
}
/// Whether a staging folder holds only what a stage stages and a commit moves aside there: files,
/// folders of a set's outputs (figures/, checkpoints/, .member-presets/, or the old copy of one
/// as .replaced-NAME) holding files, and a comparison's figures/a/ and b/. A user's folder or a
/// link put into a killed command's staging folder is not the tool's to remove with it (the
/// tenth review's N10); a user's file there cannot be told from a stage's, and goes with it.
bool staging_holds_only_its_outputs(const fs::path& folder) {
  std::error_code ec;
  const auto files_only = [&](const fs::path& f, int depth, const auto& self) -> bool {
    for (const auto& e : fs::directory_iterator(f, ec)) {
      const auto st = fs::symlink_status(e.path(), ec);
      if (fs::is_regular_file(st)) continue;
      const std::string name = e.path().filename().string();
      if (!fs::is_directory(st) || depth > 0 || (name != "a" && name != "b") || !self(e.path(), depth + 1, self)) return false;
    }
    return !ec;
  };
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    const auto st = fs::symlink_status(e.path(), ec);
    if (fs::is_regular_file(st)) continue;
    std::string name = e.path().filename().string();
    if (name.starts_with(".replaced-")) name = name.substr(std::string(".replaced-").size());
    if (!fs::is_directory(st) || !is_committed_output(name) || !files_only(e.path(), 0, files_only)) return false;
  }
  return !ec;
}
}  // namespace

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  std::vector<fs::path> stale;
  // Only where the tool writes: the folder itself and its own sub-folders (is_tool_subfolder),
  // never a user's sub-folder, nor any folder below those. Links are not followed (the
  // iterator's default), and a nested folder of its own (a sweep's member, any folder with a
  // lock or a recorded kind) is another writer's, whatever its name: the cleanup stays in this
  // folder's own files.
  const auto of_its_own = [&](const fs::directory_entry& e) {
    std::error_code e2;
    return e.is_directory(e2) && !e.is_symlink(e2) && is_folder_of_its_own(e.path());
  };
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    std::error_code e2;
    const bool folder = it->is_directory(e2) && !it->is_symlink(e2);
    if (of_its_own(*it)) {
      it.disable_recursion_pending();
    } else if (is_temporary_name(it->path())) {
      // A file (or link) of a temporary's name is a killed writer's; a folder only when it is
      // a staging folder the tool made (a user may name a folder so).
      const bool marked = folder && fs::is_regular_file(fs::symlink_status(it->path() / staging_marker, e2));
      if (marked && !staging_holds_only_its_outputs(it->path()))
        log::warn("kept '" + it->path().string() + "', a staging folder a killed command left: it holds a folder or a link that " +
                  "sfsreport does not stage (a user's?); remove it by hand once what is yours is out of it");
      else if (!folder || marked || (is_staging_name(it->path()) && half_made_staging(it->path())))
        stale.push_back(it->path());
      it.disable_recursion_pending();
    } else if (it.depth() > 0 || !is_tool_subfolder(it->path().filename().string())) {
      // Its own sub-folders' files only: the tool makes no folder below them but its staging
      // folders (above), so a folder there is a user's (the seventeenth review's 48: a
      // figures/mine/ emptied of files of a temporary's name), or another program's (dumps/).
      it.disable_recursion_pending();
    }
  }
  for (const auto& p : stale) fs::remove_all(p, ec);
}

namespace {
void write_temporary(const AtomicFile& file, std::string_view text) {
  std::ofstream out(file.temp_path(), std::ios::binary | std::ios::trunc);
  if (!out) throw RuntimeError("cannot write '" + file.temp_path().string() + "'");
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.flush();
  if (!out) throw RuntimeError("error while writing '" + file.temp_path().string() + "'");
}
}  // namespace

void write_text_atomic(const fs::path& path, std::string_view text) {
  AtomicFile file(path);
  write_temporary(file, text);
  file.commit();
}

void write_texts_atomic(const std::vector<std::pair<fs::path, std::string_view>>& files) {
  // Every temporary written before any is renamed: a full disk fails before the first rename
  // and leaves the earlier files, all of them (the renames need no space).
  std::vector<std::unique_ptr<AtomicFile>> temps;
  for (const auto& [path, text] : files) {
    temps.push_back(std::make_unique<AtomicFile>(path));
    write_temporary(*temps.back(), text);
  }
  for (auto& t : temps) t->commit();
}

std::string read_text(const fs::path& path, std::size_t max_bytes) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec))
    throw RuntimeError("'" + path.string() + "' is not a regular file (a folder, FIFO or device), so it is not read");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeError("cannot read '" + path.string() + "'");
  std::string text;
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    text.append(buf.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes)
      throw RuntimeError("'" + path.string() + "' is longer than " + std::to_string(max_bytes) + " bytes, the most it may be");
  }
  if (in.bad()) throw RuntimeError("cannot read '" + path.string() + "'");
  return text;
}

}  // namespace sfs
