#pragma once
// HTML from the mustache templates (kainjow-mustache). A view is plain JSON: strings,
// numbers (shown with format_number), booleans, lists and objects. Every value is
// inserted with {{name}}, which HTML-escapes it; templates never use the unescaped
// {{{name}}} form, so text from a preset or a file cannot inject markup.
#include <nlohmann/json.hpp>
#include <string>

namespace sfs::report {

/// Renders templates/TEMPLATE_NAME with `view`; the partial {{> style}} is templates/style.css.
/// A template that does not parse gives a RuntimeError naming it.
[[nodiscard]] std::string render_html(const std::string& template_name, const nlohmann::json& view);

/// A nested JSON object as rows of {key: "a.b.c", value: "text"}, in key order.
[[nodiscard]] nlohmann::json flatten_for_table(const nlohmann::json& j);

}  // namespace sfs::report
