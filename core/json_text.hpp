#pragma once
// JSON text in and out, without a library exception reaching the user (docs/design.md §13):
// a strict parser whose every error names the key it was reading (a number that overflows a
// double included) and that refuses a key given twice in one object (a JSON reader would keep
// the last one silently); nlohmann's exception messages in the tool's words; and text made
// valid UTF-8 before it goes into a JSON file (a folder's name may be any bytes).
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sfs {

/// The deepest nesting of arrays and objects the strict parser reads.
inline constexpr std::size_t max_json_depth = 32;

/// Parses text strictly. `what` names it in the ConfigError: "WHAT: key 'a.b[2]': ...",
/// nesting deeper than max_json_depth included (nlohmann's SAX parser does not recurse, and the
/// document is never built deeper).
[[nodiscard]] nlohmann::json parse_strict_json(const std::string& text, const std::string& what);

/// The deepest nesting parse_tool_json reads: the tool's own files (report.json holds a preset,
/// itself at most max_json_depth deep, a few levels down) never come near it.
inline constexpr int max_tool_json_depth = 64;

/// Parses a JSON file the tool wrote (a report, a stamp, a record, an HDF5 file's summary or
/// provenance attribute) as nlohmann::json::parse does, but refuses nesting deeper than
/// max_tool_json_depth with a RuntimeError naming `what`: a file edited to nest 100000 levels
/// deep parses (nlohmann's parser does not recurse) and then crashed the command with a stack
/// overflow wherever it was written out again. allow_exceptions = false: bad JSON gives a
/// discarded value, as nlohmann's parse(text, nullptr, false) does; too deep still throws.
[[nodiscard]] nlohmann::json parse_tool_json(const std::string& text, const std::string& what, bool allow_exceptions = true);

/// A json::exception's message without nlohmann's "[json.exception.KIND.N] " prefix ("key
/// 'path' not found", "type must be number, but is string"); the caller names the file.
[[nodiscard]] std::string json_error_text(const nlohmann::json::exception& e);

/// j[key] when j is an object whose key holds a string, else `fallback`: for reading a file a
/// user may have edited, where nlohmann's j.value(key, "") throws on a number there.
[[nodiscard]] std::string string_value(const nlohmann::json& j, const char* key, const std::string& fallback = {});

/// Whether s is valid UTF-8 (what a JSON string must be).
[[nodiscard]] bool is_utf8(std::string_view s);
/// s with every byte that is not part of valid UTF-8 replaced by U+FFFD: for text that is a
/// label in an output (a folder's name), not data.
[[nodiscard]] std::string utf8_text(std::string_view s);

}  // namespace sfs
