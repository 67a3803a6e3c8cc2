#include "core/preset_notes.hpp"

#include <algorithm>
#include <optional>
#include <regex>

#include "core/errors.hpp"
#include "core/prose_numbers.hpp"
#include "core/strict_json.hpp"

namespace sfs {

namespace {

using nlohmann::json;

// {a.b_c} or {a.b_c=value}: a key path of preset identifiers, and a value without braces.
const std::regex& placeholder() {
  static const std::regex re(R"(\{([A-Za-z_][A-Za-z0-9_]*(?:\.[A-Za-z_][A-Za-z0-9_]*)*)(?:=([^{}]*))?\})");
  return re;
}

const json* at_path(const json& j, const std::string& path) {
  const json* node = &j;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = path.find('.', from);
    const std::string part = path.substr(from, dot == std::string::npos ? std::string::npos : dot - from);
    if (!node->is_object() || !node->contains(part)) return nullptr;
    node = &node->at(part);
    if (dot == std::string::npos) return node;
    from = dot + 1;
  }
}

std::string text_of(const json& v) {
  if (v.is_number()) return prose::format_setting(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

/// The value a note was written for: the JSON the text reads as, else the text as a string.
json written_value(const std::string& text) {
  const json v = json::parse(text, nullptr, /*allow_exceptions=*/false);
  return v.is_discarded() ? json(text) : v;
}

bool same_value(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() == b.get<double>();
  return a == b;
}

}  // namespace

RenderedNotes render_notes(const std::vector<std::string>& notes, const json& effective) {
  RenderedNotes out;
  for (const auto& note : notes) {
    std::string text;
    std::optional<std::string> mismatch;
    auto last = note.cbegin();
    for (std::sregex_iterator it(note.begin(), note.end(), placeholder()), end; it != end; ++it) {
      const auto& m = *it;
      text.append(last, m[0].first);
      last = m[0].second;
      const json* value = at_path(effective, m[1].str());
      if (!value) {  // validation refuses these; a preset read without it keeps the text
        text += m[0].str();
        continue;
      }
      if (!m[2].matched) {
        text += text_of(*value);
      } else if (same_value(written_value(m[2].str()), *value)) {
        text += m[2].str();
      } else if (!mismatch) {
        mismatch = m[1].str() + " = " + m[2].str() + " (this run: " + text_of(*value) + ")";
      }
    }
    text.append(last, note.cend());
    if (mismatch)
      out.left_out.push_back(*mismatch);
    else
      out.notes.push_back(text);
  }
  return out;
}

void check_note_placeholders(const std::vector<std::string>& notes, const json& effective) {
  for (std::size_t i = 0; i < notes.size(); ++i)
    for (std::sregex_iterator it(notes[i].begin(), notes[i].end(), placeholder()), end; it != end; ++it)
      if (!at_path(effective, (*it)[1].str()))
        throw ConfigError(config_message("notes[" + std::to_string(i) + "]", (*it)[0].str(),
                                         "a placeholder must name a preset key (e.g. {analysis.I_cut})"));
}

}  // namespace sfs
