#pragma once
// Text to HTML for `lotus report` (studies/report_html/README.md): escaping, base64 for the
// embedded figures, CSV parsed and shown as a table, and the small Markdown subset lotus's own .md
// files use (headings, paragraphs, lists, pipe tables, code). Every piece of text that comes from a
// file goes through html_escape before it reaches the page.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lotus::studies::report_html {

/// `&`, `<`, `>`, `"` and `'` as character references, so that text from a file can go into an
/// element or a quoted attribute (HTML Living Standard, 13.1.4: text may not hold `<` or an
/// ambiguous `&`; an attribute value may not hold its quote). Bytes that are not valid UTF-8 become
/// U+FFFD first (studies/output/manifest.hpp valid_utf8), so the page is valid UTF-8.
std::string html_escape(std::string_view text);

/// Text for the inside of <script type="application/json">: the JSON with `<`, `>` and `&` as
/// \u003c, \u003e, \u0026 (still the same JSON), so `</script>` or `<!--` in a file cannot end the
/// script element (HTML Living Standard 4.12.1.3, "restrictions for contents of script elements").
std::string script_safe_json(std::string_view json);

/// Base64 of `bytes` with the standard alphabet and `=` padding (RFC 4648, section 4).
std::string base64_encode(std::string_view bytes);

/// A CSV file as rows of fields (RFC 4180: fields quoted with `"`, quotes doubled inside, commas
/// and line breaks allowed inside quotes; CRLF or LF line ends; a last line without a line end).
/// The first row is the header. A blank line is skipped. Never throws: an unclosed quote runs to
/// the end of the text, as a lenient reader would.
using CsvRows = std::vector<std::vector<std::string>>;
CsvRows parse_csv(std::string_view text);

/// True when `field` is a number as lotus's writers print it (strtod reads all of it: "1e-7",
/// "-0.5", "nan", "inf"); used to right-align a column and to find the numeric columns of a front.
bool is_number(std::string_view field);

/// A parsed CSV as an HTML table: the header row in <thead>, at most `max_rows` data rows in
/// <tbody> (numbers right-aligned), and when there are more, a line under the table saying how
/// many are not shown and how many there are. `file` (relative name) goes into data-file and the
/// caption; data-rows holds the number of data rows of the file.
std::string csv_table_html(const CsvRows& rows, const std::string& file, std::size_t max_rows);

/// The Markdown subset of lotus's .md outputs and READMEs as HTML: ATX headings (`#`..`######`,
/// shifted down by `heading_shift` levels so a file's `#` fits under the report's sections), pipe
/// tables with a `|---|` separator row (`:` alignment), `-`/`*`/`1.` lists with indented
/// continuation lines, fenced and indented code blocks, paragraphs; inline `code`, **bold**,
/// *emphasis* and [text](http...) links (other link targets are shown as their text: a shared page
/// cannot follow a relative path). Everything else is text, escaped.
std::string markdown_html(std::string_view markdown, int heading_shift = 2);

/// Inline Markdown of one line (used by markdown_html and for table cells): escaped, then code
/// spans, bold, emphasis, links.
std::string markdown_inline(std::string_view text);

}  // namespace lotus::studies::report_html
