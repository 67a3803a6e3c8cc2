#pragma once
// What the tool reads back of its own outputs (report.json, sweep.json, ensemble.json) is
// checked against the schema it was written to (report/schema/, compiled into the binary),
// with Debian's valijson, before any of it is read: a file edited by hand, truncated into
// other valid JSON, or written by a tool of another shape is refused with the key named,
// not with a library's message from deep inside a reader.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace sfs::report {

/// The text of report/schema/NAME ("report.schema.json"); std::out_of_range for another name.
[[nodiscard]] std::string_view embedded_schema(std::string_view name);

/// Empty when `doc` has the shape that report/schema/SCHEMA describes; otherwise the first
/// place it departs, in the tool's key notation: "key 'width_profile[0].z' (a string): Value
/// type not permitted by 'type' constraint." (and how many other places depart).
[[nodiscard]] std::string schema_departure(const nlohmann::json& doc, std::string_view schema);

}  // namespace sfs::report
