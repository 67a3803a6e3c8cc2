#include "report/html.hpp"

#include <kainjow/mustache.hpp>

#include "core/errors.hpp"
#include "report/format.hpp"
#include "report/templates.hpp"

namespace sfs::report {

namespace {

namespace mu = kainjow::mustache;
using nlohmann::json;

mu::data to_data(const json& j) {
  switch (j.type()) {
    case json::value_t::object: {
      mu::data d{mu::data::type::object};
      for (const auto& [k, v] : j.items()) d.set(k, to_data(v));
      return d;
    }
    case json::value_t::array: {
      mu::data d{mu::data::type::list};
      for (const auto& v : j) d.push_back(to_data(v));
      return d;
    }
    case json::value_t::string: return mu::data{j.get<std::string>()};
    case json::value_t::boolean: return mu::data{j.get<bool>()};
    case json::value_t::number_integer:
    case json::value_t::number_unsigned: return mu::data{std::to_string(j.get<long long>())};
    case json::value_t::number_float: return mu::data{format_number(j.get<double>(), 4)};
    default: return mu::data{std::string("n/a")};
  }
}

void flatten(const json& j, const std::string& prefix, json& rows) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, rows);
    return;
  }
  rows.push_back({{"key", prefix}, {"value", j.is_string() ? j.get<std::string>() : j.dump()}});
}

}  // namespace

std::string render_html(const std::string& template_name, const json& view) {
  mu::mustache tmpl{std::string(embedded_template(template_name))};
  if (!tmpl.is_valid()) throw RuntimeError("report: template " + template_name + ": " + tmpl.error_message());
  mu::data d = to_data(view);
  const std::string css(embedded_template("style.css"));
  d.set("style", mu::partial{[css] { return css; }});
  std::string out = tmpl.render(d);
  if (!tmpl.is_valid()) throw RuntimeError("report: template " + template_name + ": " + tmpl.error_message());
  return out;
}

json flatten_for_table(const json& j) {
  json rows = json::array();
  flatten(j, "", rows);
  return rows;
}

}  // namespace sfs::report
