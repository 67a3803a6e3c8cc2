#pragma once
// The HTML templates and style of templates/, compiled into the binary at build time
// (report/embed_templates.cmake), so a report never depends on where the tool runs from.
#include <stdexcept>
#include <string>
#include <string_view>

namespace sfs::report {

/// The text of templates/NAME; std::out_of_range for an unknown name.
[[nodiscard]] std::string_view embedded_template(std::string_view name);

}  // namespace sfs::report
