#pragma once
// Opens an HTML page in headless Chromium (Debian's chromium) and reports what a reader
// would see break: images that did not load or decode, resource and script errors, and
// console messages. The page is copied beside itself with a probe script as the first
// thing in <head> (so relative links resolve as in the original); network access is
// cut off, so anything fetched from outside shows up as an error too.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "test_util.hpp"

namespace sfs::test {

struct PageProbe {
  bool ran = false;                  ///< chromium ran and the probe reported back
  int images = 0;                    ///< <img> elements on the page
  std::vector<std::string> broken;   ///< src of every image that did not decode
  std::vector<std::string> errors;   ///< resource and script errors caught on the page
  std::vector<std::string> console;  ///< console lines chromium logged for the page
  std::string log;                   ///< chromium's stderr, for failure messages
};

inline bool chromium_available() { return std::system("command -v chromium >/dev/null 2>&1") == 0; }

namespace detail {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string unescape_attribute(std::string s) {
  const std::pair<const char*, const char*> entities[] = {{"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&#39;", "'"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities)
    for (std::size_t pos = 0; (pos = s.find(from, pos)) != std::string::npos; pos += std::string(to).size())
      s.replace(pos, std::string(from).size(), to);
  return s;
}

inline nlohmann::json attribute_json(const std::string& dom, const std::string& name) {
  const std::string key = name + "=\"";
  const auto at = dom.find(key);
  if (at == std::string::npos) return nullptr;
  const auto end = dom.find('"', at + key.size());
  return nlohmann::json::parse(unescape_attribute(dom.substr(at + key.size(), end - at - key.size())), nullptr, false);
}

}  // namespace detail

inline PageProbe probe_page(const std::filesystem::path& page) {
  namespace fs = std::filesystem;
  PageProbe r;
  std::string html = detail::slurp(page);
  const std::string probe =
      "<script>window.__probe_errors=[];"
      "window.addEventListener('error',function(e){var t=e.target;"
      "__probe_errors.push(t&&t.tagName?(t.tagName+' '+(t.getAttribute('src')||t.getAttribute('href'))):String(e.message));},true);"
      "window.addEventListener('load',function(){var imgs=Array.prototype.slice.call(document.images);"
      "var bad=imgs.filter(function(i){return !i.complete||i.naturalWidth===0;}).map(function(i){return i.getAttribute('src');});"
      "document.documentElement.setAttribute('data-probe-images',String(imgs.length));"
      "document.documentElement.setAttribute('data-probe-broken',JSON.stringify(bad));"
      "document.documentElement.setAttribute('data-probe-errors',JSON.stringify(__probe_errors));});</script>";
  const auto head = html.find("<head>");
  html.insert(head == std::string::npos ? 0 : head + 6, probe);
  const fs::path copy = page.parent_path() / (".probe_" + page.filename().string());
  std::ofstream(copy, std::ios::binary) << html;
  TempDir profile;
  const fs::path dom = profile / "dom.html", err = profile / "stderr.txt";
  const std::string cmd = "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run "
                          "--disable-extensions --host-resolver-rules='MAP * ~NOTFOUND' --user-data-dir='" +
                          (profile / "profile").string() + "' --enable-logging=stderr --v=0 --virtual-time-budget=15000 "
                          "--dump-dom 'file://" + fs::absolute(copy).string() + "' >'" + dom.string() + "' 2>'" + err.string() + "'";
  const int rc = std::system(cmd.c_str());
  fs::remove(copy);
  r.log = detail::slurp(err);
  const std::string text = detail::slurp(dom);
  std::istringstream lines(r.log);
  for (std::string line; std::getline(lines, line);)
    if (line.find(":CONSOLE") != std::string::npos) r.console.push_back(line);
  const auto images = detail::attribute_json(text, "data-probe-images");
  const auto broken = detail::attribute_json(text, "data-probe-broken");
  const auto errors = detail::attribute_json(text, "data-probe-errors");
  if (rc != 0 || images.is_null() || broken.is_null() || errors.is_null()) return r;
  r.ran = true;
  r.images = images.is_number() ? images.get<int>() : std::stoi(images.dump());
  for (const auto& b : broken) r.broken.push_back(b.is_string() ? b.get<std::string>() : b.dump());
  for (const auto& e : errors) r.errors.push_back(e.is_string() ? e.get<std::string>() : e.dump());
  return r;
}

}  // namespace sfs::test
