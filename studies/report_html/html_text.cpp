#include "studies/report_html/html_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <string>

#include "studies/output/manifest.hpp"

namespace lotus::studies::report_html {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool blank(std::string_view s) { return trim(s).empty(); }

std::size_t indent_of(std::string_view s) {
  std::size_t n = 0;
  for (char c : s) {
    if (c == ' ')
      ++n;
    else if (c == '\t')
      n += 4;
    else
      break;
  }
  return n;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    pos = end + 1;
  }
  return lines;
}

/// A list item's marker: "- ", "* ", "+ " or "12. "; returns the length of the marker with its
/// space (0 when the line is no item) and whether it is ordered.
std::size_t list_marker(std::string_view line, bool& ordered) {
  const std::string_view t = line;
  std::size_t i = 0;
  while (i < t.size() && (t[i] == ' ' || t[i] == '\t')) ++i;
  const std::size_t start = i;
  if (i < t.size() && (t[i] == '-' || t[i] == '*' || t[i] == '+')) {
    if (i + 1 < t.size() && t[i + 1] == ' ') {
      ordered = false;
      return i + 2;
    }
    return 0;
  }
  while (i < t.size() && t[i] >= '0' && t[i] <= '9') ++i;
  if (i > start && i - start <= 9 && i + 1 < t.size() && (t[i] == '.' || t[i] == ')') && t[i + 1] == ' ') {
    ordered = true;
    return i + 2;
  }
  return 0;
}

bool is_heading(std::string_view line, int& level, std::string_view& text) {
  const std::string_view t = trim(line);
  if (indent_of(line) >= 4) return false;
  int n = 0;
  while (n < static_cast<int>(t.size()) && t[n] == '#') ++n;
  if (n < 1 || n > 6) return false;
  if (static_cast<std::size_t>(n) < t.size() && t[n] != ' ') return false;
  level = n;
  text = trim(t.substr(n));
  while (!text.empty() && text.back() == '#') text.remove_suffix(1);
  text = trim(text);
  return true;
}

bool is_fence(std::string_view line) {
  const std::string_view t = trim(line);
  return t.size() >= 3 && (t.substr(0, 3) == "```" || t.substr(0, 3) == "~~~");
}

bool is_rule(std::string_view line) {
  const std::string_view t = trim(line);
  if (t.size() < 3) return false;
  const char c = t[0];
  if (c != '-' && c != '*' && c != '_') return false;
  return std::all_of(t.begin(), t.end(), [c](char x) { return x == c || x == ' '; });
}

/// The cells of a pipe-table row: outer pipes dropped, split at `|` outside code spans and not
/// escaped as `\|`.
std::vector<std::string> table_cells(std::string_view line) {
  std::string_view t = trim(line);
  if (!t.empty() && t.front() == '|') t.remove_prefix(1);
  if (!t.empty() && t.back() == '|' && (t.size() < 2 || t[t.size() - 2] != '\\')) t.remove_suffix(1);
  std::vector<std::string> cells;
  std::string cur;
  bool code = false;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const char c = t[i];
    if (c == '\\' && i + 1 < t.size() && t[i + 1] == '|') {
      cur += '|';
      ++i;
    } else if (c == '`') {
      code = !code;
      cur += c;
    } else if (c == '|' && !code) {
      cells.emplace_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  cells.emplace_back(trim(cur));
  return cells;
}

bool is_table_separator(std::string_view line) {
  const std::string_view t = trim(line);
  if (t.find('-') == std::string_view::npos || t.find('|') == std::string_view::npos) return false;
  for (const std::string& cell : table_cells(line)) {
    if (cell.empty()) return false;
    for (char c : cell)
      if (c != '-' && c != ':' && c != ' ') return false;
  }
  return true;
}

bool starts_table(const std::vector<std::string_view>& lines, std::size_t i) {
  return i + 1 < lines.size() && trim(lines[i]).substr(0, 1) == "|" && is_table_separator(lines[i + 1]);
}

std::string table_html(const std::vector<std::string_view>& lines, std::size_t& i) {
  const std::vector<std::string> head = table_cells(lines[i]);
  std::vector<std::string> align;
  for (const std::string& s : table_cells(lines[i + 1])) {
    const bool l = s.front() == ':', r = s.back() == ':';
    align.emplace_back(l && r ? " class=\"center\"" : r ? " class=\"num\"" : "");
  }
  auto al = [&](std::size_t k) { return k < align.size() ? align[k] : std::string(); };
  std::string h = "<div class=\"table-wrap\"><table class=\"md\"><thead><tr>";
  for (std::size_t k = 0; k < head.size(); ++k) h += "<th" + al(k) + ">" + markdown_inline(head[k]) + "</th>";
  h += "</tr></thead><tbody>";
  i += 2;
  for (; i < lines.size() && trim(lines[i]).substr(0, 1) == "|"; ++i) {
    const std::vector<std::string> cells = table_cells(lines[i]);
    h += "<tr>";
    for (std::size_t k = 0; k < cells.size(); ++k) h += "<td" + al(k) + ">" + markdown_inline(cells[k]) + "</td>";
    h += "</tr>";
  }
  return h + "</tbody></table></div>\n";
}

}  // namespace

std::string html_escape(std::string_view text) {
  const std::string utf8 = valid_utf8(std::string(text));
  std::string out;
  out.reserve(utf8.size() + utf8.size() / 8);
  for (char c : utf8) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string script_safe_json(std::string_view json) {
  std::string out;
  out.reserve(json.size());
  for (char c : json) {
    switch (c) {
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default: out += c;
    }
  }
  return out;
}

std::string base64_encode(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  // RFC 4648 section 4: each 24-bit group of input as four 6-bit indices into the alphabet.
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  // The final quantum: 8 bits give two characters and "==", 16 bits three and "=".
  const std::size_t rest = bytes.size() - i;
  if (rest == 1) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (rest == 2) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

CsvRows parse_csv(std::string_view text) {
  CsvRows rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false, any = false;  // any: the current row has begun (a field or a separator)
  auto end_row = [&] {
    if (any || !field.empty()) {
      row.push_back(field);
      rows.push_back(row);
    }
    row.clear();
    field.clear();
    any = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(field);
      field.clear();
      any = true;
    } else if (c == '\n') {
      end_row();
    } else if (c == '\r') {
      if (i + 1 < text.size() && text[i + 1] == '\n') continue;
      end_row();
    } else {
      field += c;
      any = true;
    }
  }
  end_row();
  return rows;
}

bool is_number(std::string_view field) {
  const std::string_view t = trim(field);
  if (t.empty()) return false;
  double v = 0.0;
  const char* b = t.data();
  const char* e = t.data() + t.size();
  const auto r = std::from_chars(b, e, v);
  return r.ec == std::errc() && r.ptr == e;
}

std::string csv_table_html(const CsvRows& rows, const std::string& file, std::size_t max_rows) {
  const std::size_t data_rows = rows.empty() ? 0 : rows.size() - 1;
  const std::size_t shown = std::min(data_rows, max_rows);
  std::size_t cols = 0;
  for (std::size_t r = 0; r <= shown && r < rows.size(); ++r) cols = std::max(cols, rows[r].size());
  // A column is numeric (right-aligned) when every non-empty field shown in it is a number.
  std::vector<bool> numeric(cols, true);
  for (std::size_t r = 1; r <= shown; ++r)
    for (std::size_t k = 0; k < cols; ++k)
      if (k < rows[r].size() && !rows[r][k].empty() && !is_number(rows[r][k])) numeric[k] = false;
  const std::string f = html_escape(file);
  std::string h = "<div class=\"table-wrap csv\"><table class=\"data\" data-file=\"" + f + "\" data-rows=\"" +
                  std::to_string(data_rows) + "\" data-shown=\"" + std::to_string(shown) + "\">";
  h += "<caption>" + f + " &mdash; " + std::to_string(data_rows) + (data_rows == 1 ? " row" : " rows") + ", " +
       std::to_string(cols) + (cols == 1 ? " column" : " columns") + "</caption><thead><tr>";
  if (!rows.empty())
    for (std::size_t k = 0; k < cols; ++k)
      h += "<th>" + (k < rows[0].size() ? html_escape(rows[0][k]) : std::string()) + "</th>";
  h += "</tr></thead><tbody>";
  for (std::size_t r = 1; r <= shown; ++r) {
    h += "<tr>";
    for (std::size_t k = 0; k < cols; ++k)
      h += std::string(numeric[k] ? "<td class=\"num\">" : "<td>") +
           (k < rows[r].size() ? html_escape(rows[r][k]) : std::string()) + "</td>";
    h += "</tr>";
  }
  h += "</tbody></table></div>\n";
  if (shown < data_rows)
    h += "<p class=\"more\">First " + std::to_string(shown) + " of " + std::to_string(data_rows) + " rows shown (" +
         std::to_string(data_rows - shown) + " more in " + f + ").</p>\n";
  return h;
}

std::string markdown_inline(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\\' && i + 1 < text.size() &&
        std::string_view("\\`*_[]()#|<>!-.+").find(text[i + 1]) != std::string_view::npos) {
      out += html_escape(text.substr(i + 1, 1));
      ++i;
      continue;
    }
    if (c == '`') {
      const std::size_t close = text.find('`', i + 1);
      if (close != std::string_view::npos) {
        out += "<code>" + html_escape(text.substr(i + 1, close - i - 1)) + "</code>";
        i = close;
        continue;
      }
    }
    if (c == '*' && i + 1 < text.size() && text[i + 1] == '*') {
      const std::size_t close = text.find("**", i + 2);
      if (close != std::string_view::npos && close > i + 2) {
        out += "<strong>" + markdown_inline(text.substr(i + 2, close - i - 2)) + "</strong>";
        i = close + 1;
        continue;
      }
    }
    if (c == '*' && i + 1 < text.size() && text[i + 1] != ' ' && text[i + 1] != '*') {
      const std::size_t close = text.find('*', i + 1);
      if (close != std::string_view::npos && text[close - 1] != ' ') {
        out += "<em>" + markdown_inline(text.substr(i + 1, close - i - 1)) + "</em>";
        i = close;
        continue;
      }
    }
    if (c == '[') {
      const std::size_t mid = text.find("](", i + 1);
      const std::size_t close = mid == std::string_view::npos ? mid : text.find(')', mid + 2);
      if (close != std::string_view::npos && text.substr(i + 1, mid - i - 1).find('[') == std::string_view::npos) {
        const std::string_view label = text.substr(i + 1, mid - i - 1);
        const std::string_view target = text.substr(mid + 2, close - mid - 2);
        if (target.substr(0, 8) == "https://" || target.substr(0, 7) == "http://")
          out += "<a href=\"" + html_escape(target) + "\">" + markdown_inline(label) + "</a>";
        else
          out += "<span class=\"link\" title=\"" + html_escape(target) + "\">" + markdown_inline(label) + "</span>";
        i = close;
        continue;
      }
    }
    out += html_escape(text.substr(i, 1));
  }
  return out;
}

std::string markdown_html(std::string_view markdown, int heading_shift) {
  const std::vector<std::string_view> lines = split_lines(markdown);
  std::string h;
  std::string para;
  auto flush = [&] {
    if (!para.empty()) h += "<p>" + para + "</p>\n";
    para.clear();
  };
  std::size_t i = 0;
  while (i < lines.size()) {
    const std::string_view line = lines[i];
    int level = 0;
    std::string_view htext;
    bool ordered = false;
    if (blank(line)) {
      flush();
      ++i;
    } else if (is_fence(line)) {
      flush();
      std::string code;
      for (++i; i < lines.size() && !is_fence(lines[i]); ++i) code += std::string(lines[i]) + "\n";
      if (i < lines.size()) ++i;  // the closing fence
      h += "<pre><code>" + html_escape(code) + "</code></pre>\n";
    } else if (para.empty() && indent_of(line) >= 4) {
      // An indented code block (the READMEs' commands); ends at the first line indented less.
      std::string code;
      std::size_t last = i;
      for (std::size_t j = i; j < lines.size() && (blank(lines[j]) || indent_of(lines[j]) >= 4); ++j)
        if (!blank(lines[j])) last = j;
      for (; i <= last; ++i) {
        std::string_view l = lines[i];
        std::size_t cut = 0, w = 0;
        while (cut < l.size() && w < 4 && (l[cut] == ' ' || l[cut] == '\t')) w += l[cut++] == '\t' ? 4 : 1;
        code += std::string(l.substr(cut)) + "\n";
      }
      h += "<pre><code>" + html_escape(code) + "</code></pre>\n";
    } else if (is_heading(line, level, htext)) {
      flush();
      const int n = std::clamp(level + heading_shift, 1, 6);
      h += fmt::format("<h{0}>{1}</h{0}>\n", n, markdown_inline(htext));
      ++i;
    } else if (starts_table(lines, i)) {
      flush();
      h += table_html(lines, i);
    } else if (is_rule(line) && list_marker(line, ordered) == 0) {
      flush();
      h += "<hr>\n";
      ++i;
    } else if (trim(line).substr(0, 1) == ">") {
      flush();
      std::string quote;
      for (; i < lines.size() && trim(lines[i]).substr(0, 1) == ">"; ++i) {
        std::string_view q = trim(lines[i]).substr(1);
        if (!quote.empty()) quote += ' ';
        quote += markdown_inline(trim(q));
      }
      h += "<blockquote>" + quote + "</blockquote>\n";
    } else if (list_marker(line, ordered) > 0) {
      flush();
      const bool list_ordered = ordered;
      h += list_ordered ? "<ol>\n" : "<ul>\n";
      std::string item;
      while (i < lines.size()) {
        const std::string_view l = lines[i];
        bool o = false;
        const std::size_t m = list_marker(l, o);
        if (m > 0) {
          if (!item.empty()) h += "<li>" + item + "</li>\n";
          item = markdown_inline(trim(l.substr(m)));
          ++i;
        } else if (!blank(l) && !is_heading(l, level, htext) && !starts_table(lines, i) && !is_fence(l)) {
          item += ' ';  // a continuation line of the item
          item += markdown_inline(trim(l));
          ++i;
        } else if (blank(l)) {
          // A blank line ends the list unless the next non-blank line is another item.
          std::size_t j = i;
          while (j < lines.size() && blank(lines[j])) ++j;
          if (j < lines.size() && list_marker(lines[j], o) > 0) {
            i = j;
          } else {
            break;
          }
        } else {
          break;
        }
      }
      if (!item.empty()) h += "<li>" + item + "</li>\n";
      h += list_ordered ? "</ol>\n" : "</ul>\n";
    } else {
      if (!para.empty()) para += '\n';
      para += markdown_inline(trim(line));
      ++i;
    }
  }
  flush();
  return h;
}

}  // namespace lotus::studies::report_html
