#pragma once
// Where an exported deck's dumps are: dumps/ and the first 16 hex digits of the SHA-256 of the
// packing.data beside it (the rule of lammps::deck_files_for_data, written out here so that the
// tests check the deck against it rather than take it from the code under test).
#include <filesystem>

#include "core/sha256.hpp"

namespace sfs::test {

inline std::filesystem::path lammps_dumps(const std::filesystem::path& deck_folder) {
  return deck_folder / "dumps" / sfs::sha256_file(deck_folder / "packing.data").substr(0, 16);
}

}  // namespace sfs::test
