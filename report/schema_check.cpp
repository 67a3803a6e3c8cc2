#include "report/schema_check.hpp"

#include <map>
#include <memory>
#include <mutex>
#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

namespace sfs::report {

namespace {

using nlohmann::json;

/// The parsed schema of each name, parsed once per process. The schemas say draft 2020-12;
/// they use only keywords whose meaning draft 7 (what valijson reads) shares, and $defs only
/// as the target of local references.
const valijson::Schema& parsed_schema(std::string_view name) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<valijson::Schema>, std::less<>> cache;
  const std::lock_guard lock(mutex);
  if (const auto it = cache.find(name); it != cache.end()) return *it->second;
  const json text = json::parse(embedded_schema(name));
  auto schema = std::make_unique<valijson::Schema>();
  valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
  const valijson::adapters::NlohmannJsonAdapter adapter(text);
  parser.populateSchema(adapter, *schema);
  return *cache.emplace(std::string(name), std::move(schema)).first->second;
}

/// valijson's context ("<root>", "[width_profile]", "[0]", "[z]") as a JSON pointer and in the
/// tool's key notation ("width_profile[0].z").
std::pair<json::json_pointer, std::string> place_of(const std::vector<std::string>& context, const json& doc) {
  json::json_pointer pointer;
  std::string key;
  const json* at = &doc;
  for (const auto& part : context) {
    if (part.size() < 2 || part.front() != '[' || part.back() != ']') continue;  // "<root>"
    const std::string token = part.substr(1, part.size() - 2);
    const bool index = at && at->is_array();
    key += index ? "[" + token + "]" : (key.empty() ? "" : ".") + token;
    pointer /= token;
    at = at && doc.contains(pointer) ? &doc.at(pointer) : nullptr;
  }
  return {pointer, key};
}

}  // namespace

std::string schema_departure(const json& doc, std::string_view schema) {
  valijson::Validator validator;
  valijson::ValidationResults results;
  const valijson::adapters::NlohmannJsonAdapter adapter(doc);
  if (validator.validate(parsed_schema(schema), adapter, &results)) return {};
  // The validator reports each departure with the failures of the objects around it ("Failed
  // to validate against schema associated with property ..."); the departure itself is named.
  std::vector<valijson::ValidationResults::Error> errors;
  for (valijson::ValidationResults::Error e; results.popError(e);) errors.push_back(e);
  std::size_t first = 0, departures = 0;
  for (std::size_t k = 0; k < errors.size(); ++k)
    if (!errors[k].description.starts_with("Failed to validate")) {
      if (departures++ == 0) first = k;
    }
  const auto& e = errors.at(first);
  const auto [pointer, key] = place_of(e.context, doc);
  std::string where = key.empty() ? "the top level" : "key '" + key + "'";
  if (doc.contains(pointer)) where += std::string(" (") + doc.at(pointer).type_name() + ")";
  std::string text = where + ": " + e.description;
  if (departures > 1) text += " (and " + std::to_string(departures - 1) + " more departures)";
  return text;
}

}  // namespace sfs::report
