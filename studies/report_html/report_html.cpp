#include "studies/report_html/report_html.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "core/errors/input_error.hpp"
#include "core/version/version.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/sha256.hpp"
#include "studies/report_html/html_text.hpp"
#include "studies/report_html/report_assets.hpp"

namespace lotus::studies::report_html {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kWhere = "lotus report";
/// Files larger than this are listed, not read (a results store, a huge sample file).
constexpr std::uintmax_t kMaxReadBytes = 64ull << 20;
/// Sub-folder depth searched below DIR (batch's samples/, pareto's gto_geo/).
constexpr int kMaxDepth = 3;
constexpr std::size_t kMaxFiles = 5000;
/// CSV files shown as tables (the others are listed under All files).
constexpr std::size_t kMaxTables = 200;

struct Entry {
  std::string rel;  ///< relative to DIR, '/'-separated
  fs::path path;
  std::uintmax_t bytes = 0;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string ext_of(const std::string& rel) { return lower(fs::path(rel).extension().string()); }

/// Natural order ("fig9" before "fig10"): runs of digits compare as numbers.
bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ie = i, je = j;
      while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
      while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
      std::string_view da(a.data() + i, ie - i), db(b.data() + j, je - j);
      while (da.size() > 1 && da.front() == '0') da.remove_prefix(1);
      while (db.size() > 1 && db.front() == '0') db.remove_prefix(1);
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::optional<std::string> read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return std::nullopt;
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) return std::nullopt;
  return ss.str();
}

std::string human_bytes(std::uintmax_t b) {
  if (b < 1024) return fmt::format("{} B", b);
  if (b < 1024 * 1024) return fmt::format("{:.1f} KiB", static_cast<double>(b) / 1024.0);
  return fmt::format("{:.2f} MiB", static_cast<double>(b) / (1024.0 * 1024.0));
}

/// The folder's files (hidden ones - the lock, atomic-write temporaries - and `skip` left out),
/// in natural order of their relative names.
std::vector<Entry> collect_files(const fs::path& dir, const std::string& shown_dir, const fs::path& skip) {
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  if (ec)
    throw InputError(kWhere, "DIR", shown_dir,
                     "an output folder of a lotus command that can be read (reading it failed: " + ec.message() + ")");
  std::vector<Entry> files;
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    if (!name.empty() && name[0] == '.') {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (it->is_directory(ec)) {
      if (it.depth() + 1 > kMaxDepth) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec)) continue;
    if (!skip.empty() && fs::weakly_canonical(p, ec) == skip) continue;
    Entry e;
    e.rel = p.lexically_relative(dir).generic_string();
    e.path = p;
    e.bytes = it->file_size(ec);
    files.push_back(std::move(e));
    if (files.size() >= kMaxFiles) break;
  }
  std::sort(files.begin(), files.end(), [](const Entry& a, const Entry& b) { return natural_less(a.rel, b.rel); });
  return files;
}

/// A JSON scalar as text for a card or a table cell (numbers to 6 significant digits; the full
/// value stays in the pretty-printed file).
std::string scalar_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) return fmt::format("{:.6g}", v.get<double>());
  if (v.is_null()) return "null";
  return v.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string dump(const json& j, int indent = -1) { return j.dump(indent, ' ', false, json::error_handler_t::replace); }

/// A JSON object pretty-printed (2 spaces, as lotus writes it) with its top-level scalars - the
/// key figures - marked.
std::string pretty_json_html(const json& j) {
  if (!j.is_object()) return html_escape(dump(j, 2));
  std::string h = "{\n";
  std::size_t k = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++k) {
    std::string val = dump(it.value(), 2);
    std::string indented;
    for (char c : val) indented += c == '\n' ? std::string("\n  ") : std::string(1, c);
    std::string line = "  " + dump(json(it.key())) + ": " + indented + (k + 1 < j.size() ? "," : "");
    const bool scalar = !it.value().is_object() && !it.value().is_array();
    h += scalar ? "<span class=\"hl\">" + html_escape(line) + "</span>\n" : html_escape(line) + "\n";
  }
  return h + "}";
}

/// The top-level scalars of a JSON object as cards (the key figures), leaving out the keys whose
/// value `already` shows.
std::string cards_html(const json& j, const json& already = json::object(), std::size_t max_cards = 30) {
  if (!j.is_object()) return "";
  std::string h = "<div class=\"cards\">";
  std::size_t n = 0;
  for (auto it = j.begin(); it != j.end() && n < max_cards; ++it) {
    if (it.value().is_object() || it.value().is_array()) continue;
    if (already.is_object() && already.contains(it.key()) && already[it.key()] == it.value()) continue;
    const std::string text = scalar_text(it.value());
    h += "<div class=\"card\"><div class=\"k\">" + html_escape(it.key()) + "</div><div class=\"v" +
         (it.value().is_string() && text.size() > 14 ? " s" : "") + "\" title=\"" + html_escape(dump(it.value())) +
         "\">" + html_escape(text) + "</div></div>";
    ++n;
  }
  return n == 0 ? "" : h + "</div>\n";
}

bool ok_word(const std::string& s) {
  const std::string l = lower(s);
  return l == "completed" || l == "converged" || l == "ok" || l == "success" || l == "solve_succeeded";
}

std::string badge(const std::string& text, const std::string& cls = "") {
  return "<span class=\"badge" + (cls.empty() ? "" : " " + cls) + "\">" + html_escape(text) + "</span>";
}

struct InputCheck {
  enum class State { shown, changed, missing } state = State::missing;
  std::string shown_path;  ///< where it was found (as the page names it)
  std::string found_sha;   ///< the changed file's hash
  std::string text;
};

/// Finds a manifest input: the path as written (relative to the current folder), then the same
/// relative path below each folder above DIR (a run started in the repository root names
/// studies/scenarios/x.toml; the report may run elsewhere). Only a file whose SHA-256 is the
/// manifest's is shown: another file at that place would not be what the run read.
InputCheck check_input(const std::string& file, const std::string& sha, const ReportOptions& opt) {
  InputCheck c;
  std::vector<std::pair<fs::path, std::string>> candidates;
  const fs::path given(file);
  candidates.emplace_back(given, file);
  if (given.is_relative()) {
    std::error_code ec;
    fs::path up = fs::absolute(opt.dir, ec).lexically_normal();
    fs::path shown = fs::path(opt.dir);
    for (int k = 0; k < 12 && !up.empty() && !ec; ++k) {
      if (!up.has_relative_path()) {
        candidates.emplace_back(up / given, (shown / given).lexically_normal().generic_string());
        break;
      }
      candidates.emplace_back(up / given, (shown / given).lexically_normal().generic_string());
      up = up.parent_path();
      shown /= "..";
    }
  }
  c.shown_path = file;
  for (const auto& [p, shown] : candidates) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    std::string got;
    try {
      got = sha256_file_hex(p.string());
    } catch (const std::exception&) {
      continue;
    }
    if (got == sha) {
      const auto text = read_file(p);
      if (!text) continue;
      c.state = InputCheck::State::shown;
      c.shown_path = shown;
      c.text = *text;
      return c;
    }
    if (c.state == InputCheck::State::missing) {
      c.state = InputCheck::State::changed;
      c.shown_path = shown;
      c.found_sha = got;
    }
  }
  return c;
}

std::string text_preview(const std::string& text, std::size_t max_lines, std::size_t& total_lines) {
  total_lines = 0;
  std::size_t cut = std::string::npos;
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') {
      ++total_lines;
      if (total_lines == max_lines) cut = i + 1;
    }
  if (!text.empty() && text.back() != '\n') ++total_lines;
  return cut == std::string::npos ? text : text.substr(0, cut);
}

bool looks_text(const std::string& ext, const std::string& content) {
  static const std::vector<std::string> kText = {".oem", ".txt", ".log", ".toml", ".py",  ".sh",  ".yaml",
                                                 ".yml", ".xml", ".kvn", ".cfg",  ".ini", ".tle", ".tsv"};
  if (std::find(kText.begin(), kText.end(), ext) != kText.end()) return true;
  const std::string_view head(content.data(), std::min<std::size_t>(content.size(), 4096));
  if (head.find('\0') != std::string_view::npos) return false;
  return valid_utf8(std::string(head)) == head;
}

struct Page {
  std::vector<std::pair<std::string, std::string>> toc;  ///< id, title
  std::string body;
  void section(const std::string& id, const std::string& title, const std::string& content) {
    toc.emplace_back(id, title);
    body += "<section id=\"" + id + "\"><h2>" + html_escape(title) + "</h2>\n" + content + "</section>\n";
  }
};

std::string image_mime(const std::string& ext) {
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".gif") return "image/gif";
  return "";
}

/// The write-ahead log and shared-memory index of an SQLite database (results.sqlite-wal, -shm) and
/// its rollback journal: they exist while the store is open and are removed when it closes.
bool is_sqlite_side_file(const std::string& file) {
  for (const char* suffix : {"-wal", "-shm", "-journal"}) {
    const std::string s(suffix);
    if (file.size() > s.size() && file.compare(file.size() - s.size(), s.size(), s) == 0) return true;
  }
  return false;
}

/// Provenance of one manifest: the build and run facts, the data files, and each output's
/// recorded SHA-256 against the file as it is now.
std::string manifest_html(const json& m, const fs::path& dir, ReportFacts& facts) {
  std::string h = "<div class=\"table-wrap\"><table class=\"kv\"><tbody>";
  for (const char* k : {"command", "lotus_version", "git_hash", "git_dirty", "build_type", "compiler", "compiler_flags",
                        "host", "start_utc", "end_utc", "threads"}) {
    if (!m.contains(k)) continue;
    h += "<tr><th>" + std::string(k) + "</th><td><code>" + html_escape(scalar_text(m[k])) + "</code></td></tr>";
  }
  if (m.contains("seeds") && !m["seeds"].empty())
    h += "<tr><th>seeds</th><td><code>" + html_escape(dump(m["seeds"])) + "</code></td></tr>";
  if (m.contains("run") && m["run"].is_object())
    for (auto it = m["run"].begin(); it != m["run"].end(); ++it)
      h += "<tr><th>run." + html_escape(it.key()) + "</th><td><code>" + html_escape(scalar_text(it.value())) +
           "</code></td></tr>";
  h += "</tbody></table></div>\n";
  if (m.contains("data_files") && m["data_files"].is_array() && !m["data_files"].empty()) {
    h += "<h3>Data files read</h3><div class=\"table-wrap\"><table class=\"md\"><thead><tr><th>file (in the data "
         "folder)</th><th>SHA-256</th></tr></thead><tbody>";
    for (const json& d : m["data_files"])
      if (d.is_object())
        h += "<tr><td><code>" + html_escape(scalar_text(d.value("file", json("")))) + "</code></td><td><code>" +
             html_escape(scalar_text(d.value("sha256", json("")))) + "</code></td></tr>";
    h += "</tbody></table></div>\n";
  }
  if (m.contains("outputs") && m["outputs"].is_array()) {
    h += "<h3>Outputs and their hashes</h3><p class=\"note\">Each output's SHA-256 as the manifest recorded it, "
         "checked against the file in the folder now.</p><div class=\"table-wrap\"><table class=\"md outputs\">"
         "<thead><tr><th>file</th><th>what</th><th class=\"num\">bytes</th><th>SHA-256 (manifest)</th><th>now</th>"
         "</tr></thead><tbody>";
    for (const json& o : m["outputs"]) {
      if (!o.is_object() || !o.contains("file") || !o["file"].is_string()) continue;
      const std::string file = o["file"].get<std::string>();
      const std::string sha = o.contains("sha256") && o["sha256"].is_string() ? o["sha256"].get<std::string>() : "";
      std::string state, cls;
      const fs::path p = dir / file;
      std::error_code ec;
      const fs::path rel = fs::path(file).lexically_normal();
      const bool inside = !rel.is_absolute() && !rel.empty() && *rel.begin() != "..";
      if (sha.empty()) {
        state = "not hashed";
      } else if (!inside) {
        state = "outside the folder: not checked";
      } else if (!fs::is_regular_file(p, ec) && is_sqlite_side_file(file)) {
        state = "gone (SQLite's journal of the results store, removed when the store closed)";
      } else if (!fs::is_regular_file(p, ec)) {
        state = "missing";
        cls = "badv";
        ++facts.outputs_missing;
      } else {
        std::string now;
        try {
          now = sha256_file_hex(p.string());
        } catch (const std::exception&) {
          now = "unreadable";
        }
        ++facts.outputs_checked;
        if (now == sha) {
          state = "same";
          cls = "good";
        } else {
          state = "changed (now " + now.substr(0, 12) + "...)";
          cls = "badv";
          ++facts.outputs_changed;
        }
      }
      h += "<tr><td><code>" + html_escape(file) + "</code></td><td>" +
           html_escape(o.contains("description") ? scalar_text(o["description"]) : "") + "</td><td class=\"num\">" +
           html_escape(o.contains("bytes") ? scalar_text(o["bytes"]) : "") + "</td><td><code title=\"" +
           html_escape(sha) + "\">" + html_escape(sha.substr(0, 16)) + (sha.size() > 16 ? "&hellip;" : "") +
           "</code></td><td" + (cls.empty() ? "" : " class=\"" + cls + "\"") + ">" + html_escape(state) + "</td></tr>";
    }
    h += "</tbody></table></div>\n";
  }
  return h;
}

}  // namespace

bool is_front_csv(const std::string& file_name) {
  const std::string name = lower(fs::path(file_name).filename().string());
  if (name.size() < 4 || name.substr(name.size() - 4) != ".csv") return false;
  const std::string stem = name.substr(0, name.size() - 4);
  return stem.rfind("front", 0) == 0 || stem.rfind("eps_", 0) == 0 || stem.find("sweep") != std::string::npos ||
         stem == "cases";
}

FrontAxes choose_front_axes(const std::vector<std::string>& header, const std::vector<int>& numeric,
                            const std::vector<int>& text_columns, const std::vector<std::size_t>& distinct_values) {
  FrontAxes a;
  auto name = [&](int k) { return lower(header[static_cast<std::size_t>(k)]); };
  auto exact = [&](const std::vector<std::string>& names, int not_this) {
    for (const std::string& n : names)
      for (int k : numeric)
        if (k != not_this && name(k) == n) return k;
    return -1;
  };
  auto containing = [&](const std::string& part, int not_this) {
    for (int k : numeric)
      if (k != not_this && name(k).find(part) != std::string::npos) return k;
    return -1;
  };
  // The objectives of lotus's fronts: time of flight against propellant (pareto, gto-geo-front, ocp).
  a.y = exact({"propellant_kg", "propellant", "deorbit_propellant_kg", "propellant_used_kg"}, -1);
  if (a.y < 0) a.y = containing("propellant", -1);
  if (a.y < 0) a.y = exact({"dv_m_s", "delta_v_m_s", "deorbit_dv_m_s"}, -1);
  a.x = exact({"tof_days", "tof_d", "tof_tu", "tof_s", "time_of_flight_days"}, a.y);
  if (a.x < 0) a.x = containing("tof", a.y);
  // Else the first numeric columns that are not a row counter (a sweep's first parameter).
  auto counter = [&](int k) {
    const std::string n = name(k);
    return n == "case" || n == "index" || n == "row" || n == "sn" || n == "generation";
  };
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t i = 0; a.x < 0 && i < numeric.size(); ++i)
      if (numeric[i] != a.y && (pass == 1 || !counter(numeric[i]))) a.x = numeric[i];
    for (std::size_t i = 0; a.y < 0 && i < numeric.size(); ++i)
      if (numeric[i] != a.x && (pass == 1 || !counter(numeric[i]))) a.y = numeric[i];
  }
  // Colour: the first of these columns whose values differ (a sweep whose cases all completed is
  // coloured by something that tells them apart), else the first present.
  int first = -1;
  for (const char* n : {"law", "outcome", "status", "adaptive_outcome", "feasible"})
    for (int k : text_columns)
      if (name(k) == n) {
        if (first < 0) first = k;
        const auto ku = static_cast<std::size_t>(k);
        if (a.color < 0 && ku < distinct_values.size() && distinct_values[ku] >= 2) a.color = k;
      }
  if (a.color < 0) a.color = first;
  return a;
}

std::string build_report(const ReportOptions& opt, ReportFacts* facts_out, const std::string& skip) {
  ReportFacts facts;
  const fs::path dir(opt.dir);
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (opt.dir.empty() || !fs::exists(st))
    throw InputError(kWhere, "DIR", opt.dir,
                     "an existing output folder of a lotus command (run, sweep, batch, pareto, ...): " +
                         std::string(ec ? ec.message() : "no such file or folder"));
  if (!fs::is_directory(st))
    throw InputError(kWhere, "DIR", opt.dir, "an output folder of a lotus command (this is a file, not a folder)");
  const fs::path skip_path = skip.empty() ? fs::path() : fs::weakly_canonical(skip, ec);
  const std::vector<Entry> files = collect_files(dir, opt.dir, skip_path);

  // The manifests: manifest.json (every command), manifest_ocp.json (`lotus ocp`, which shares
  // pareto's folder), any other manifest*.json at the top.
  std::vector<const Entry*> manifests;
  for (const Entry& e : files)
    if (e.rel.find('/') == std::string::npos && e.rel.rfind("manifest", 0) == 0 && ext_of(e.rel) == ".json")
      manifests.push_back(&e);
  std::stable_sort(manifests.begin(), manifests.end(), [](const Entry* a, const Entry* b) {
    return a->rel == "manifest.json" && b->rel != "manifest.json";
  });
  if (manifests.empty())
    throw InputError(kWhere, "DIR", opt.dir,
                     "a finished lotus output folder: it holds manifest.json, which every command writes last (" +
                         (dir / "manifest.json").generic_string() + " does not exist)");
  std::vector<json> mjson;
  for (const Entry* e : manifests) {
    const auto text = read_file(e->path);
    json m = text ? json::parse(*text, nullptr, false) : json();
    if (!m.is_object())
      throw InputError((fs::path(opt.dir) / e->rel).generic_string(), "manifest",
                       text ? "not a JSON object" : "unreadable",
                       "the manifest a lotus command wrote (a JSON object with command, inputs and outputs)");
    mjson.push_back(std::move(m));
  }
  const json& manifest = mjson.front();

  // Descriptions of outputs, from every manifest.
  std::map<std::string, std::string> described;
  for (const json& m : mjson)
    if (m.contains("outputs") && m["outputs"].is_array())
      for (const json& o : m["outputs"])
        if (o.is_object() && o.contains("file") && o["file"].is_string() && o.contains("description"))
          described[o["file"].get<std::string>()] = scalar_text(o["description"]);

  // summary.json at the top, if any: the header's status and the overview's key figures.
  json summary;
  for (const Entry& e : files)
    if (e.rel == "summary.json")
      if (const auto t = read_file(e.path)) summary = json::parse(*t, nullptr, false);
  const json run = manifest.contains("run") && manifest["run"].is_object() ? manifest["run"] : json::object();

  Page page;
  // --- Overview: key figures.
  {
    std::string h;
    if (summary.is_object()) {
      h += "<p class=\"note\">Key figures of <code>summary.json</code> (its top-level values).</p>";
      h += cards_html(summary);
    }
    if (const std::string c = cards_html(run, summary); !c.empty())
      h += "<p class=\"note\">What the command recorded in its manifest (<code>run</code>).</p>" + c;
    std::size_t n_img = 0, n_csv = 0, n_md = 0, n_json = 0;
    for (const Entry& e : files) {
      const std::string x = ext_of(e.rel);
      n_img += image_mime(x).empty() ? 0 : 1;
      n_csv += x == ".csv";
      n_md += x == ".md";
      n_json += x == ".json";
    }
    h += fmt::format(
        "<p class=\"note\">The folder holds {} files: {} figures, {} CSV tables, {} Markdown files, {} "
        "JSON files.</p>\n",
        files.size(), n_img, n_csv, n_md, n_json);
    page.section("overview", "Overview", h);
  }
  // --- Figures.
  {
    std::string h = "<div class=\"figs\">\n";
    for (const Entry& e : files) {
      const std::string mime = image_mime(ext_of(e.rel));
      if (mime.empty()) continue;
      std::string caption = "<b>" + html_escape(e.rel) + "</b> &middot; " + human_bytes(e.bytes);
      if (auto it = described.find(e.rel); it != described.end()) caption += " &middot; " + html_escape(it->second);
      const auto bytes = e.bytes <= kMaxReadBytes ? read_file(e.path) : std::nullopt;
      if (!bytes) {
        h += "<figure><figcaption>" + caption + ": not embedded (unreadable or over 64 MiB)</figcaption></figure>\n";
        continue;
      }
      h += "<figure><img alt=\"" + html_escape(e.rel) + "\" data-file=\"" + html_escape(e.rel) +
           "\" src=\"data:" + mime + ";base64," + base64_encode(*bytes) + "\"><figcaption>" + caption +
           "</figcaption></figure>\n";
      facts.figures.push_back(e.rel);
    }
    h += "</div>\n";
    if (!facts.figures.empty()) page.section("figures", "Figures", h);
  }

  // --- CSV: parsed once, drawn as fronts and shown as tables.
  std::vector<std::pair<const Entry*, CsvRows>> csvs;
  for (const Entry& e : files)
    if (ext_of(e.rel) == ".csv") {
      if (e.bytes > kMaxReadBytes) continue;
      if (const auto t = read_file(e.path)) csvs.emplace_back(&e, parse_csv(*t));
    }
  {
    std::string h;
    int k = 0;
    for (const auto& [e, rows] : csvs) {
      if (!is_front_csv(e->rel) || rows.size() < 2) continue;
      const std::vector<std::string>& header = rows[0];
      std::vector<int> numeric, text_cols;
      std::vector<std::size_t> distinct(header.size(), 0);
      for (std::size_t c = 0; c < header.size(); ++c) {
        std::set<std::string> values;
        for (std::size_t r = 1; r < rows.size() && values.size() < 2; ++r)
          values.insert(c < rows[r].size() ? rows[r][c] : std::string());
        distinct[c] = values.size();
        bool num = true, any = false;
        for (std::size_t r = 1; r < rows.size(); ++r) {
          if (c >= rows[r].size() || rows[r][c].empty()) continue;
          any = true;
          if (!is_number(rows[r][c])) num = false;
        }
        (num && any ? numeric : text_cols).push_back(static_cast<int>(c));
      }
      if (numeric.size() < 2) continue;
      const FrontAxes ax = choose_front_axes(header, numeric, text_cols, distinct);
      const std::size_t n = std::min(rows.size() - 1, opt.max_front_rows);
      json data = {{"file", e->rel}, {"columns", header}, {"numeric", numeric},
                   {"x", ax.x},      {"y", ax.y},         {"color", ax.color}};
      json jr = json::array();
      for (std::size_t r = 1; r <= n; ++r) jr.push_back(rows[r]);
      data["rows"] = std::move(jr);
      const std::string id = "front-data-" + std::to_string(k++);
      h += "<div class=\"front\" data-file=\"" + html_escape(e->rel) + "\" data-rows=\"" +
           std::to_string(rows.size() - 1) + "\" data-source=\"" + id + "\"><h3>" + html_escape(e->rel) + "</h3>";
      if (auto it = described.find(e->rel); it != described.end())
        h += "<p class=\"note\">" + html_escape(it->second) + "</p>";
      if (n < rows.size() - 1)
        h += "<p class=\"note\">The first " + std::to_string(n) + " of " + std::to_string(rows.size() - 1) +
             " rows are drawn.</p>";
      h += "<p class=\"note drawn\"></p></div>\n<script type=\"application/json\" id=\"" + id + "\">" +
           script_safe_json(dump(data)) + "</script>\n";
      facts.fronts.push_back(e->rel);
    }
    if (!facts.fronts.empty())
      page.section("fronts", "Interactive fronts",
                   "<p class=\"note\">Each front or sweep CSV as a scatter: choose the columns of the axes; the "
                   "pointer on a point shows that row's every column (its decision variables and outcomes).</p>\n" +
                       h);
  }
  // --- Markdown documents (tables, budgets, the READMEs of sub-folders).
  {
    std::string h;
    for (const Entry& e : files) {
      if (ext_of(e.rel) != ".md" || e.rel == "README.md") continue;
      const auto t = e.bytes <= kMaxReadBytes ? read_file(e.path) : std::nullopt;
      if (!t) continue;
      h += "<div class=\"doc\" data-file=\"" + html_escape(e.rel) + "\"><h3>" + html_escape(e.rel) + "</h3>";
      if (auto it = described.find(e.rel); it != described.end())
        h += "<p class=\"note\">" + html_escape(it->second) + "</p>";
      h += markdown_html(*t, 3) + "</div>\n";
      facts.documents.push_back(e.rel);
    }
    if (!h.empty()) page.section("documents", "Documents and Markdown tables", h);
  }

  {
    std::string h;
    std::size_t not_shown = 0;
    for (const auto& [e, rows] : csvs) {
      // A batch of thousands of cases has as many samples/*.csv: the page shows the first ones.
      if (facts.tables.size() >= kMaxTables) {
        ++not_shown;
        continue;
      }
      h += "<h3 id=\"csv-" + std::to_string(facts.tables.size()) + "\">" + html_escape(e->rel) + "</h3>";
      if (auto it = described.find(e->rel); it != described.end())
        h += "<p class=\"note\">" + html_escape(it->second) + "</p>";
      h += csv_table_html(rows, e->rel, opt.max_table_rows);
      facts.tables.push_back(e->rel);
    }
    if (not_shown > 0)
      h += fmt::format(
          "<p class=\"more\">{} more CSV files are not shown as tables (the first {} are); All files lists "
          "them.</p>\n",
          not_shown, kMaxTables);
    if (!facts.tables.empty()) page.section("tables", "Tables (CSV)", h);
  }

  // --- JSON files other than the manifests.
  {
    std::string h;
    for (const Entry& e : files) {
      if (ext_of(e.rel) != ".json") continue;
      if (std::find(manifests.begin(), manifests.end(), &e) != manifests.end()) continue;
      const auto t = e.bytes <= kMaxReadBytes ? read_file(e.path) : std::nullopt;
      if (!t) continue;
      const json j = json::parse(*t, nullptr, false);
      h += "<h3>" + html_escape(e.rel) + "</h3>";
      if (j.is_discarded()) {
        h += "<p class=\"note\">Not valid JSON; shown as text.</p><pre>" + html_escape(*t) + "</pre>\n";
        continue;
      }
      h += cards_html(j);
      h += std::string("<details") + (t->size() <= 8192 ? " open" : "") + "><summary>" + html_escape(e.rel) +
           " pretty-printed (" + human_bytes(e.bytes) + "; key figures marked)</summary><pre class=\"json\">" +
           pretty_json_html(j) + "</pre></details>\n";
    }
    if (!h.empty()) page.section("summary", "Summaries (JSON)", h);
  }

  // --- The folder's README.md (what a curated folder says it found).
  for (const Entry& e : files)
    if (e.rel == "README.md")
      if (const auto t = read_file(e.path))
        page.section("about", "About this folder (README.md)",
                     "<div class=\"doc\">" + markdown_html(*t, 1) + "</div>\n");

  // --- Inputs: the scenario (or sweep, cases...) text, only if it is the file the run read.
  {
    std::string h;
    for (const json& m : mjson) {
      if (!m.contains("inputs") || !m["inputs"].is_array()) continue;
      for (const json& in : m["inputs"]) {
        if (!in.is_object() || !in.contains("file") || !in["file"].is_string()) continue;
        const std::string file = in["file"].get<std::string>();
        const std::string sha =
            in.contains("sha256") && in["sha256"].is_string() ? in["sha256"].get<std::string>() : "";
        const std::string role = in.contains("role") ? scalar_text(in["role"]) : "input";
        const InputCheck c = check_input(file, sha, opt);
        h += "<h3>" + html_escape(role) + ": <code>" + html_escape(file) + "</code></h3>";
        h += "<p class=\"note\">SHA-256 in the manifest: <code>" + html_escape(sha) + "</code></p>";
        if (c.state == InputCheck::State::shown) {
          std::size_t lines = 0;
          text_preview(c.text, 1, lines);
          h += "<p class=\"note\">Found at <code>" + html_escape(c.shown_path) + "</code> with the same SHA-256 (" +
               std::to_string(lines) + " lines): this is the file the run read.</p><pre class=\"input\" data-file=\"" +
               html_escape(file) + "\">" + html_escape(c.text) + "</pre>\n";
          facts.inputs_shown.push_back(file);
        } else if (c.state == InputCheck::State::changed) {
          h += "<p class=\"note input-changed\"><b>Not shown:</b> the file at <code>" + html_escape(c.shown_path) +
               "</code> has SHA-256 <code>" + html_escape(c.found_sha) +
               "</code>, not the manifest's: it changed after the run, so it is not the input this run read.</p>\n";
          facts.inputs_changed.push_back(file);
        } else {
          h += "<p class=\"note input-missing\"><b>Not shown:</b> <code>" + html_escape(file) +
               "</code> is no longer where the manifest says (looked for it relative to the current folder and to "
               "each folder above " +
               html_escape(opt.dir) + ").</p>\n";
          facts.inputs_missing.push_back(file);
        }
      }
    }
    if (!h.empty()) page.section("inputs", "Inputs", h);
  }

  // --- Provenance: every manifest.
  {
    std::string h;
    for (std::size_t i = 0; i < manifests.size(); ++i) {
      h += "<h3>" + html_escape(manifests[i]->rel) + "</h3>" + manifest_html(mjson[i], dir, facts);
      h += "<details><summary>" + html_escape(manifests[i]->rel) + " as written</summary><pre class=\"json\">" +
           html_escape(dump(mjson[i], 2)) + "</pre></details>\n";
    }
    page.section("provenance", "Provenance (manifest)", h);
  }

  // --- Every file, with the text files' first lines.
  {
    std::string h =
        "<div class=\"table-wrap\"><table class=\"md files\"><thead><tr><th>file</th><th class=\"num\">bytes</th>"
        "<th>shown as</th></tr></thead><tbody>";
    std::string previews;
    for (const Entry& e : files) {
      const std::string x = ext_of(e.rel);
      std::string as;
      if (!image_mime(x).empty())
        as = "figure";
      else if (x == ".csv")
        as = std::find(facts.fronts.begin(), facts.fronts.end(), e.rel) != facts.fronts.end() ? "table and front"
                                                                                              : "table";
      else if (x == ".md")
        as = e.rel == "README.md" ? "about" : "document";
      else if (x == ".json")
        as = std::find(manifests.begin(), manifests.end(), &e) != manifests.end() ? "provenance" : "summary";
      if (as.empty() && e.bytes <= kMaxReadBytes) {
        if (const auto t = read_file(e.path); t && looks_text(x, *t)) {
          std::size_t total = 0;
          const std::string head = text_preview(*t, opt.max_text_lines, total);
          const std::size_t shown = std::min(total, opt.max_text_lines);
          previews += "<details><summary><code>" + html_escape(e.rel) + "</code>: first " + std::to_string(shown) +
                      " of " + std::to_string(total) + " lines</summary><pre>" + html_escape(head) +
                      "</pre></details>\n";
          as = "text (first lines below)";
        }
      }
      if (as.empty()) as = "listed only";
      h += "<tr><td><code>" + html_escape(e.rel) + "</code></td><td class=\"num\">" + std::to_string(e.bytes) +
           "</td><td>" + html_escape(as) + "</td></tr>";
    }
    h += "</tbody></table></div>\n" + previews;
    page.section("files", "All files", h);
  }

  // --- The page: header, table of contents, sections, footer, the script.
  std::string title = run.contains("scenario") && run["scenario"].is_string() ? run["scenario"].get<std::string>() : "";
  if (title.empty() && summary.is_object() && summary.contains("scenario") && summary["scenario"].is_string())
    title = fs::path(summary["scenario"].get<std::string>()).stem().string();
  // A scenario given as a file (pareto's manifest names the file): its name without the folder.
  if (title.find('/') != std::string::npos || ext_of(title) == ".toml") title = fs::path(title).stem().string();
  if (title.empty()) {
    fs::path d = fs::path(opt.dir).lexically_normal();
    if (d.filename().empty()) d = d.parent_path();  // "results/x/"
    title = d.filename().string();
  }
  if (title.empty() || title == ".") title = opt.dir;
  const std::string command = manifest.contains("command") ? scalar_text(manifest["command"]) : "lotus";

  std::string badges = badge(command);
  std::string status = run.contains("status") ? scalar_text(run["status"]) : "";
  if (status.empty() && summary.is_object() && summary.contains("status") && summary["status"].is_string())
    status = summary["status"].get<std::string>();
  if (!status.empty()) badges += badge("status: " + status, ok_word(status) ? "ok" : "bad");
  if (summary.is_object() && summary.contains("feasible") && summary["feasible"].is_boolean())
    badges += summary["feasible"].get<bool>() ? badge("verdict: feasible", "ok")
                                              : badge("verdict: not feasible (lotus exits 1)", "bad");
  for (const char* k : {"failed", "input_errors"}) {
    const json* v = run.contains(k) ? &run[k] : summary.is_object() && summary.contains(k) ? &summary[k] : nullptr;
    if (v && v->is_number())
      badges += badge(std::string(k) + ": " + scalar_text(*v), v->get<double>() > 0 ? "bad" : "ok");
  }
  if (summary.is_object() && summary.contains("outcomes") && summary["outcomes"].is_object())
    for (auto it = summary["outcomes"].begin(); it != summary["outcomes"].end(); ++it)
      badges += badge(it.key() + ": " + scalar_text(it.value()), ok_word(it.key()) ? "ok" : "warn");
  if (facts.outputs_changed + facts.outputs_missing > 0)
    badges += badge(
        fmt::format("outputs: {} changed, {} missing since the run", facts.outputs_changed, facts.outputs_missing),
        "warn");
  if (!facts.inputs_changed.empty() || !facts.inputs_missing.empty())
    badges += badge("input text not shown (changed or missing)", "warn");

  std::string sub = html_escape(opt.dir);
  if (manifest.contains("end_utc")) sub += " &middot; finished " + html_escape(scalar_text(manifest["end_utc"]));
  if (manifest.contains("lotus_version"))
    sub += " &middot; lotus " + html_escape(scalar_text(manifest["lotus_version"]));
  if (manifest.contains("git_hash")) {
    const std::string g = scalar_text(manifest["git_hash"]);
    sub += " &middot; git " + html_escape(g.substr(0, 12));
    if (manifest.contains("git_dirty") && manifest["git_dirty"].is_boolean() && manifest["git_dirty"].get<bool>())
      sub += " (modified tree)";
  }

  std::string html = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  html += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  // No network: the page may load nothing but itself and its data: URIs.
  html +=
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n";
  html += "<title>lotus report: " + html_escape(title) + "</title>\n<style>" + std::string(report_css()) +
          "</style>\n</head>\n<body>\n";
  html += "<pre id=\"lotus-errors\" hidden></pre>\n";
  html += "<header class=\"top\"><h1>" + html_escape(title) + "</h1><div class=\"sub\">" + sub +
          "</div><div class=\"badges\">" + badges + "</div></header>\n<main>\n";
  html += "<nav class=\"toc\"><h2>Contents</h2><ol>";
  for (const auto& [id, t] : page.toc) html += "<li><a href=\"#" + id + "\">" + html_escape(t) + "</a></li>";
  html += "</ol></nav>\n" + page.body;
  html += "<footer>Written by <code>lotus report</code> (lotus " + html_escape(std::string(lotus::version())) +
          ") from the folder " + html_escape(opt.dir) +
          ". One self-contained file: the figures are embedded and the page fetches nothing.</footer>\n</main>\n";
  html += "<script>" + std::string(report_js()) + "</script>\n</body>\n</html>\n";
  if (facts_out) *facts_out = std::move(facts);
  return html;
}

int report_command(const ReportOptions& opt, std::ostream& out) {
  const fs::path page = opt.out_file.empty() ? fs::path(opt.dir) / "report.html" : fs::path(opt.out_file);
  const std::string shown = page.generic_string();
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(page, ec);
  if (fs::exists(st) && fs::is_directory(st))
    throw InputError(kWhere, "--out", shown, "a file name for the page (this is a folder)");
  if (fs::exists(st) && !opt.overwrite)
    throw InputError(kWhere, "--out", shown, "a file that does not exist yet, or --overwrite to replace it");
  ReportFacts facts;
  const std::string html = build_report(opt, &facts, page.string());
  if (page.has_parent_path()) {
    fs::create_directories(page.parent_path(), ec);
    if (ec)
      throw OutputError("cannot write " + shown + ": creating its folder failed: " + ec.message() +
                        " (--out must name a file in a folder that can be created)");
  }
  write_file_atomic(page, html);
  if (opt.json) {
    out << dump(json{{"report", shown},
                     {"bytes", html.size()},
                     {"figures", facts.figures},
                     {"tables", facts.tables},
                     {"fronts", facts.fronts},
                     {"documents", facts.documents},
                     {"inputs_shown", facts.inputs_shown},
                     {"inputs_missing", facts.inputs_missing},
                     {"inputs_changed", facts.inputs_changed},
                     {"outputs_checked", facts.outputs_checked},
                     {"outputs_changed", facts.outputs_changed},
                     {"outputs_missing", facts.outputs_missing}})
        << "\n";
  } else {
    out << fmt::format(
        "lotus report: wrote {} ({}): {} figures, {} tables, {} interactive fronts, {} documents; inputs: {} shown, "
        "{} changed, {} missing; outputs: {} checked, {} changed, {} missing\n",
        shown, human_bytes(html.size()), facts.figures.size(), facts.tables.size(), facts.fronts.size(),
        facts.documents.size(), facts.inputs_shown.size(), facts.inputs_changed.size(), facts.inputs_missing.size(),
        facts.outputs_checked, facts.outputs_changed, facts.outputs_missing);
  }
  return 0;
}

}  // namespace lotus::studies::report_html
