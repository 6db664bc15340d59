#include "studies/scenario/toml_text.hpp"

#include <algorithm>
#include <charconv>
#include <sstream>

namespace lotus::studies::toml_text {

std::string join(const Keys& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

bool contains(const Keys& v, std::string_view x) { return std::find(v.begin(), v.end(), x) != v.end(); }

std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string text_of(const toml::node& n) {
  if (const auto* s = n.as_string()) return "\"" + s->get() + "\"";
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return number_text(f->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  if (n.is_table()) return "a table";
  if (const auto* a = n.as_array()) {
    if (a->is_array_of_tables() && !a->empty()) return "an array of tables";
    Keys items;
    for (const auto& e : *a) items.push_back(text_of(e));
    return "[" + join(items) + "]";
  }
  std::ostringstream os;  // dates and times
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::array: return "an array";
    case toml::node_type::table: return "a table";
    default: return "a TOML date/time (dates are quoted ISO 8601 strings here)";
  }
}

std::string line_text(std::string_view text, std::size_t line) {
  std::size_t begin = 0;
  for (std::size_t l = 1; l < line && begin != std::string_view::npos; ++l) {
    begin = text.find('\n', begin);
    if (begin != std::string_view::npos) ++begin;
  }
  if (begin == std::string_view::npos || begin > text.size()) return "";
  const std::size_t end = std::min(text.find('\n', begin), text.size());
  std::string s(text.substr(begin, end - begin));
  if (!s.empty() && s.back() == '\r') s.pop_back();
  return s;
}

}  // namespace lotus::studies::toml_text
