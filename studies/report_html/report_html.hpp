#pragma once
// `lotus report DIR`: any command's output folder as one self-contained HTML page
// (studies/report_html/README.md). The page embeds the figures (PNG as base64 data: URIs), shows
// every CSV and Markdown table, the JSON summaries pretty-printed with their key figures, the
// manifest (build, inputs, outputs, each hash checked against the files as they are now), the
// input files' text when they are still where the manifest says with the same SHA-256, and an SVG
// scatter of every front CSV (hover a point: its row). Nothing is fetched when the page is opened.
#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

namespace lotus::studies::report_html {

struct ReportOptions {
  std::string dir;       ///< the output folder (as the user named it; shown in the page)
  std::string out_file;  ///< the page; "" = DIR/report.html
  bool overwrite = false;
  std::size_t max_table_rows = 50;     ///< rows of a CSV shown as a table (the rest counted)
  std::size_t max_text_lines = 40;     ///< lines of a text file (OEM, log) shown
  std::size_t max_front_rows = 20000;  ///< rows of a front CSV drawn as points
  bool json = false;                   ///< print one JSON line of what was written
};

/// What a page holds (the command prints it; tests check it against the folder).
struct ReportFacts {
  std::vector<std::string> figures;                                       ///< embedded images, relative to DIR
  std::vector<std::string> tables;                                        ///< CSV files shown as tables
  std::vector<std::string> fronts;                                        ///< CSV files drawn as interactive fronts
  std::vector<std::string> documents;                                     ///< Markdown files rendered
  std::vector<std::string> inputs_shown, inputs_missing, inputs_changed;  ///< manifest inputs
  std::size_t outputs_checked = 0, outputs_changed = 0, outputs_missing = 0;
};

/// The page for `opt.dir`. Throws InputError naming the folder when it does not exist, is not a
/// folder, cannot be read, or holds no manifest.json (nor manifest_ocp.json): a folder without a
/// manifest is not a finished lotus run. `skip` is a file inside DIR left out of the page (the page
/// itself, when it is written into DIR).
std::string build_report(const ReportOptions& opt, ReportFacts* facts = nullptr, const std::string& skip = "");

/// The command: builds the page and writes it (default DIR/report.html) with the checked atomic
/// write (studies/output/atomic_write.hpp). An existing file is refused (InputError naming --out)
/// unless opt.overwrite. Prints one line (or one JSON object with --json) naming the page, its size
/// and what it holds. Returns 0.
int report_command(const ReportOptions& opt, std::ostream& out);

/// The report's choice of axes for a front CSV: the column indices of x and y (objectives: time of
/// flight on x, propellant on y when the columns are there; else the first numeric columns) among
/// `numeric` (indices of the numeric columns), and of a text column to colour by (law, outcome,
/// status, ...: the first whose values differ, by `distinct_values`, the number of distinct values
/// of each column counted up to 2; else the first present) or -1.
struct FrontAxes {
  int x = -1, y = -1, color = -1;
};
FrontAxes choose_front_axes(const std::vector<std::string>& header, const std::vector<int>& numeric,
                            const std::vector<int>& text_columns, const std::vector<std::size_t>& distinct_values = {});

/// True when a CSV's name marks it as a front or a sweep (front*.csv, eps_*.csv, *sweep*.csv,
/// cases.csv): those get an interactive scatter besides their table.
bool is_front_csv(const std::string& file_name);

}  // namespace lotus::studies::report_html
