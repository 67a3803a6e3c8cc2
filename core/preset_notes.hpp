#pragma once
// A preset's notes quote its keys' values through placeholders, so that a note never states a
// value the run does not have (docs/design.md §8):
//   {key.path}        the run's value of that key (a number as written, prose::format_setting);
//   {key.path=VALUE}  the note was written for that value (a JSON literal, or plain text): it is
//                     printed as written while the run's value equals it, and the whole note is
//                     left out when the run's value differs (a `--set`, a sweep member), since
//                     its reasoning was for VALUE.
// Braces around anything else are plain text.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sfs {

/// The notes as a run with the effective preset `effective` (Preset::to_json) prints them,
/// and one line per note left out, naming the key, the value it was written for and the run's.
struct RenderedNotes {
  std::vector<std::string> notes;
  std::vector<std::string> left_out;
};
[[nodiscard]] RenderedNotes render_notes(const std::vector<std::string>& notes, const nlohmann::json& effective);

/// Throws ConfigError naming the note and the placeholder when a placeholder names no key of
/// `effective` (preset validation).
void check_note_placeholders(const std::vector<std::string>& notes, const nlohmann::json& effective);

}  // namespace sfs
