#include "core/json_text.hpp"

#include <vector>

#include "core/errors.hpp"

namespace sfs {

using nlohmann::json;

namespace {

/// Builds the document as nlohmann's own DOM parser does, keeping the path of keys it is in.
class StrictDom : public nlohmann::json_sax<json> {
public:
  json root;
  std::string error;  ///< set when the parse stopped

  bool null() override { return add(nullptr); }
  bool boolean(bool v) override { return add(v); }
  bool number_integer(number_integer_t v) override { return add(v); }
  bool number_unsigned(number_unsigned_t v) override { return add(v); }
  bool number_float(number_float_t v, const string_t&) override { return add(v); }
  bool string(string_t& v) override { return add(v); }
  bool binary(binary_t& v) override { return add(json::binary(v)); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Level& top = levels_.back();
    top.key = k;
    top.has_key = true;
    top.has_value = false;
    if (top.node->contains(k)) {
      error = "key '" + path() + "' appears twice (a JSON reader keeps only the last; give it once)";
      return false;
    }
    return true;
  }
  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& e) override {
    const std::string where = location();
    if (e.id == 406)  // nlohmann's "number overflow"
      error = where + "the number " + token + " is beyond the range of a double";
    else
      error = where + "not valid JSON at byte " + std::to_string(position) + ": " + json_error_text(e);
    return false;
  }

private:
  struct Level {
    json* node;
    std::string key;  ///< the object's current key
    bool has_key = false;    ///< whether the object has a key yet (one may be "")
    bool has_value = false;  ///< whether that key's value was read (a value, or a container opened)
  };
  std::vector<Level> levels_;

  /// "a.b[2].c": the keys and indices down to the value being read. An array above the
  /// innermost level holds that value's container as its last element; the innermost one
  /// receives the value next.
  /// (Of the outermost `depth` levels: all by default.)
  [[nodiscard]] std::string path(std::size_t depth) const {
    std::string p;
    for (std::size_t k = 0; k < depth; ++k) {
      const Level& l = levels_[k];
      if (l.node->is_array()) {
        const std::size_t size = l.node->size();
        p += '[';
        p += std::to_string(k + 1 < depth && size > 0 ? size - 1 : size);
        p += ']';
      } else {
        if (!p.empty()) p += '.';
        p += l.key.empty() && l.has_key ? std::string("\"\"") : l.key;  // an empty key, shown
      }
    }
    return p.empty() ? "(top level)" : p;
  }
  [[nodiscard]] std::string path() const { return path(levels_.size()); }
  /// Where the parse stopped, for its message: in a key's value, or after it (a bad next key,
  /// a missing comma), or in an object before its first key.
  [[nodiscard]] std::string location() const {
    if (levels_.empty()) return {};
    const Level& top = levels_.back();
    if (top.node->is_object() && !top.has_key) {
      if (levels_.size() == 1) return "at the top level: ";
      return "in '" + path(levels_.size() - 1) + "', before its first key: ";
    }
    if (top.node->is_object() && top.has_value) return "after key '" + path() + "': ";
    return "key '" + path() + "': ";
  }
  json* place(json&& v) {
    if (levels_.empty()) {
      root = std::move(v);
      return &root;
    }
    json& top = *levels_.back().node;
    if (top.is_array()) {
      top.push_back(std::move(v));
      return &top.back();
    }
    json& slot = top[levels_.back().key];
    slot = std::move(v);
    levels_.back().has_value = true;
    return &slot;
  }
  bool add(json&& v) {
    (void)place(std::move(v));
    return true;
  }
  bool open(json&& container) {
    // Deeper than any file of the tool's needs: refused where it happens, named (a value's
    // destructor recurses, so a file of a million '[' would overflow the stack).
    if (levels_.size() >= max_json_depth) {
      error = "key '" + path() + "': nests arrays or objects more than " + std::to_string(max_json_depth) + " deep";
      return false;
    }
    json* node = place(std::move(container));
    levels_.push_back({node, {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return true;
  }
};

}  // namespace

namespace {
/// nlohmann's reader ends the text at a NUL byte and takes what came before it: '{"seed":7}\0
/// {"seed":8}' read as seed 7 (the thirteenth review's F7). No JSON text holds one.
std::string nul_byte_said(const std::string& text) {
  const auto at = text.find('\0');
  return at == std::string::npos ? std::string() : "a NUL byte at offset " + std::to_string(at) + ": not JSON text";
}
}  // namespace

json parse_strict_json(const std::string& text, const std::string& what) {
  if (const std::string nul = nul_byte_said(text); !nul.empty()) throw ConfigError(what + ": " + nul);
  StrictDom dom;
  const bool ok = json::sax_parse(text, &dom, json::input_format_t::json, /*strict=*/true);
  if (!ok || !dom.error.empty())
    throw ConfigError(what + ": " + (dom.error.empty() ? std::string("not valid JSON") : dom.error));
  return std::move(dom.root);
}

json parse_tool_json(const std::string& text, const std::string& what, bool allow_exceptions) {
  if (const std::string nul = nul_byte_said(text); !nul.empty()) {
    if (!allow_exceptions) return json(json::value_t::discarded);
    throw RuntimeError(what + ": " + nul);
  }
  const json::parser_callback_t bounded = [&what](int depth, json::parse_event_t event, json&) {
    if (depth > max_tool_json_depth && (event == json::parse_event_t::object_start || event == json::parse_event_t::array_start))
      throw RuntimeError(what + " nests arrays or objects more than " + std::to_string(max_tool_json_depth) +
                         " levels deep: not a file as sfsreport writes it");
    return true;
  };
  return json::parse(text, bounded, allow_exceptions);
}

std::string json_error_text(const json::exception& e) {
  std::string m = e.what();
  if (m.starts_with("[json.exception.")) {
    const auto close = m.find("] ");
    if (close != std::string::npos) m = m.substr(close + 2);
  }
  return m;
}

namespace {
/// The length of the valid UTF-8 sequence at s[i], or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto c = static_cast<unsigned char>(s[i]);
  std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  // Overlong forms, surrogates and code points beyond U+10FFFF are not UTF-8 either.
  const auto c1 = static_cast<unsigned char>(n > 1 ? s[i + 1] : 0);
  if ((n == 2 && c < 0xC2) || (n == 3 && c == 0xE0 && c1 < 0xA0) || (n == 3 && c == 0xED && c1 >= 0xA0) ||
      (n == 4 && c == 0xF0 && c1 < 0x90) || (n == 4 && (c > 0xF4 || (c == 0xF4 && c1 >= 0x90))))
    return 0;
  return n;
}
}  // namespace

bool is_utf8(std::string_view s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto n = utf8_length(s, i);
    if (n == 0) return false;
    i += n;
  }
  return true;
}

std::string utf8_text(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const auto n = utf8_length(s, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::string string_value(const nlohmann::json& j, const char* key, const std::string& fallback) {
  if (!j.is_object()) return fallback;
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : fallback;
}

}  // namespace sfs
