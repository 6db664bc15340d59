// studies/report_html: the text-to-HTML pieces of `lotus report` (escaping, base64, CSV, the
// Markdown subset), the choice of a front's axes, the page of a synthetic output folder, and the
// errors for a folder that is missing, unreadable or holds no manifest. The page in a real browser
// is tested by tests/studies/report_chromium.py (ctest report_chromium).
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/errors/input_error.hpp"
#include "studies/output/sha256.hpp"
#include "studies/report_html/html_text.hpp"
#include "studies/report_html/report_html.hpp"

namespace {
namespace fs = std::filesystem;
using namespace lotus::studies::report_html;

fs::path fresh_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("lotus_report_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}
std::size_t count(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (std::size_t pos = hay.find(needle); pos != std::string::npos; pos = hay.find(needle, pos + needle.size())) ++n;
  return n;
}

TEST(HtmlEscape, TheFiveCharactersAndInvalidUtf8) {
  // HTML Living Standard 13.1: '<' starts a tag and '&' a character reference in text; '"' and '\''
  // end a quoted attribute value. Each becomes its named or numeric character reference.
  const std::string got = html_escape("<a href=\"x\">Tom & 'Jerry'</a>");
  std::cout << "html_escape: " << got << "\n";
  EXPECT_EQ(got, "&lt;a href=&quot;x&quot;&gt;Tom &amp; &#39;Jerry&#39;&lt;/a&gt;");
  // A byte that is not UTF-8 (0xFF never occurs in UTF-8, RFC 3629 section 1) becomes U+FFFD.
  EXPECT_EQ(html_escape("a\xff"
                        "b"),
            "a\xEF\xBF\xBD"
            "b");
  // Inside <script type="application/json">, "</script>" would end the element (HTML Living
  // Standard 4.12.1.3); as \u003c/script\u003e it is the same JSON string.
  EXPECT_EQ(script_safe_json(R"(["</script><!--&"])"), R"(["\u003c/script\u003e\u003c!--\u0026"])");
  const nlohmann::json back = nlohmann::json::parse(script_safe_json(R"(["</script>&"])"));
  EXPECT_EQ(back[0].get<std::string>(), "</script>&");
}

TEST(Base64, Rfc4648Section10Vectors) {
  // RFC 4648 section 10 (test vectors), exact.
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, want] : vectors) {
    const std::string got = base64_encode(in);
    std::cout << "BASE64(\"" << in << "\") = \"" << got << "\"\n";
    EXPECT_EQ(got, want) << in;
  }
  // Bytes above 0x7F and the last two alphabet characters (RFC 4648 Table 1: 62 '+', 63 '/'):
  // 0x00 0xFF 0xFE = 000000 001111 111111 111110 = indices 0, 15, 63, 62.
  EXPECT_EQ(base64_encode(std::string("\x00\xff\xfe", 3)), "AP/+");
}

TEST(Csv, Rfc4180Fields) {
  // RFC 4180 section 2: quoted fields, doubled quotes (rule 7), line breaks and commas inside
  // quotes (rule 6), CRLF line ends, a last record without a line break (rule 2), empty fields.
  const CsvRows rows = parse_csv("a,b,c\r\n\"aaa\",\"b\"\"bb\",\"c,\r\ncc\"\r\n1,,3\r\nx,y,z");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[1][0], "aaa");
  EXPECT_EQ(rows[1][1], "b\"bb");
  EXPECT_EQ(rows[1][2], "c,\r\ncc");
  ASSERT_EQ(rows[2].size(), 3u);
  EXPECT_EQ(rows[2][1], "");
  EXPECT_EQ(rows[3][2], "z");
  EXPECT_TRUE(is_number("-1.5e-07"));
  EXPECT_TRUE(is_number("42"));
  EXPECT_FALSE(is_number("completed"));
  EXPECT_FALSE(is_number("1.5x"));
  EXPECT_FALSE(is_number(""));
}

TEST(Csv, TableShowsTheFirstRowsAndCountsTheRest) {
  const CsvRows rows = parse_csv("name,<value>\nalpha,1.5\nbeta,<b>2</b>\ngamma,3\n");
  const std::string h = csv_table_html(rows, "x&y.csv", 2);
  std::cout << h << "\n";
  // 3 data rows, 2 shown: one header row and 2 body rows, and the line counting the third.
  EXPECT_EQ(count(h, "<tr>"), 3u);
  EXPECT_NE(h.find("data-rows=\"3\""), std::string::npos);
  EXPECT_NE(h.find("data-shown=\"2\""), std::string::npos);
  EXPECT_NE(h.find("First 2 of 3 rows shown (1 more in x&amp;y.csv)."), std::string::npos);
  // Every piece of text from the file is escaped: no tag from the file reaches the page.
  EXPECT_NE(h.find("<th>&lt;value&gt;</th>"), std::string::npos);
  EXPECT_NE(h.find("&lt;b&gt;2&lt;/b&gt;"), std::string::npos);
  EXPECT_EQ(h.find("<b>2"), std::string::npos);
  // A column is right-aligned only when every shown field is a number ("<b>2</b>" is not).
  EXPECT_EQ(count(h, "<td class=\"num\">"), 0u);
  const std::string all = csv_table_html(parse_csv("a,b\n1,2\n3,4\n"), "n.csv", 50);
  EXPECT_EQ(count(all, "<td class=\"num\">"), 4u);
  EXPECT_EQ(all.find("more in"), std::string::npos);
}

TEST(Markdown, TablesHeadingsListsAndCode) {
  const std::string md =
      "# Budget\n\nText with `code` and **bold** & <tag>.\n\n"
      "| phase | dV (m/s) | note |\n|---|---:|:---:|\n| transfer | 497.37 | a \\| b |\n| **total** | 755.5 | |\n\n"
      "- one\n  continued\n- two\n\n    build/studies/lotus run x\n";
  const std::string h = markdown_html(md, 2);
  std::cout << h << "\n";
  EXPECT_NE(h.find("<h3>Budget</h3>"), std::string::npos);  // '#' shifted by 2
  EXPECT_NE(h.find("<code>code</code>"), std::string::npos);
  EXPECT_NE(h.find("<strong>bold</strong> &amp; &lt;tag&gt;."), std::string::npos);
  EXPECT_EQ(count(h, "<table"), 1u);
  EXPECT_EQ(count(h, "<tr>"), 3u);  // header and two rows
  EXPECT_NE(h.find("<th class=\"num\">dV (m/s)</th>"), std::string::npos);
  EXPECT_NE(h.find("<td class=\"center\">a | b</td>"), std::string::npos);
  EXPECT_NE(h.find("<li>one continued</li>"), std::string::npos);
  EXPECT_NE(h.find("<pre><code>build/studies/lotus run x\n</code></pre>"), std::string::npos);
}

TEST(Fronts, AxesAreTheObjectives) {
  // results/pareto/front_dag.csv's header: time of flight against propellant, coloured by law.
  const std::vector<std::string> pareto = {"law",      "eta_min",          "w_a",      "w_e",       "w_i",
                                           "thrust_n", "start_delay_days", "tof_days", "leg_days",  "propellant_kg",
                                           "dv_m_s",   "plane_error_deg",  "outcome",  "generation"};
  const FrontAxes a = choose_front_axes(pareto, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 13}, {0, 12});
  EXPECT_EQ(a.x, 7);
  EXPECT_EQ(a.y, 9);
  EXPECT_EQ(a.color, 0);
  // results/pareto/gto_geo/front_qlaw.csv: canonical units.
  const std::vector<std::string> gto = {"tof_TU",     "propellant",       "final_mass",     "segments",
                                        "generation", "adaptive_outcome", "adaptive_tof_TU"};
  const FrontAxes g = choose_front_axes(gto, {0, 1, 2, 3, 4, 6}, {5});
  EXPECT_EQ(g.x, 0);
  EXPECT_EQ(g.y, 1);
  EXPECT_EQ(g.color, 5);
  // A sweep (lotus sweep's sweep.csv): no time of flight; x is the first swept value, not the case
  // counter.
  const std::vector<std::string> sweep = {"case", "target.mass_kg", "thruster.isp_s", "status", "propellant_kg"};
  const FrontAxes s = choose_front_axes(sweep, {0, 1, 2, 4}, {3});
  EXPECT_EQ(s.x, 1);
  EXPECT_EQ(s.y, 4);
  EXPECT_EQ(s.color, 3);
  // Every case "completed" but "feasible" differs: coloured by feasible.
  const std::vector<std::string> sweep2 = {"case", "target.mass_kg", "status", "feasible", "propellant_kg"};
  EXPECT_EQ(choose_front_axes(sweep2, {0, 1, 4}, {2, 3}, {6, 3, 1, 2, 6}).color, 3);
  EXPECT_EQ(choose_front_axes(sweep2, {0, 1, 4}, {2, 3}, {6, 3, 1, 1, 6}).color, 2);
  EXPECT_TRUE(is_front_csv("front_qlaw.csv"));
  EXPECT_TRUE(is_front_csv("eps_dag.csv"));
  EXPECT_TRUE(is_front_csv("sweep.csv"));
  EXPECT_TRUE(is_front_csv("capture_sweep.csv"));
  EXPECT_FALSE(is_front_csv("history.csv"));
  EXPECT_FALSE(is_front_csv("front_qlaw.json"));
}

TEST(ReportFolder, MissingUnreadableOrWithoutManifestIsAnInputError) {
  const fs::path d = fresh_dir("errors");
  auto expect_input_error = [](const std::string& dir, const std::string& names) {
    ReportOptions o;
    o.dir = dir;
    try {
      (void)build_report(o);
      ADD_FAILURE() << "no error for " << dir;
    } catch (const lotus::InputError& e) {
      std::cout << "InputError: " << e.what() << "\n";
      EXPECT_EQ(e.field(), "DIR");
      EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
    }
  };
  expect_input_error((d / "nothing_here").string(), (d / "nothing_here").string());
  // Unreadable also for root: a path through a regular file (ENOTDIR, POSIX open(2)).
  put(d / "plain_file", "x");
  expect_input_error((d / "plain_file" / "sub").string(), (d / "plain_file" / "sub").string());
  expect_input_error((d / "plain_file").string(), "not a folder");
  // A folder without manifest.json: not a finished run.
  fs::create_directories(d / "no_manifest");
  put(d / "no_manifest" / "front_dag.csv", "a,b\n1,2\n");
  expect_input_error((d / "no_manifest").string(), (d / "no_manifest" / "manifest.json").generic_string());
  // A manifest that is not JSON names the manifest file.
  put(d / "bad" / "manifest.json", "{ not json");
  ReportOptions o;
  o.dir = (d / "bad").string();
  try {
    (void)build_report(o);
    ADD_FAILURE() << "no error for a broken manifest";
  } catch (const lotus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(ReportFolder, PageOfASyntheticFolder) {
  const fs::path d = fresh_dir("page");
  const fs::path out = d / "run";
  // Bytes of every value 0..255 stand in for a PNG: the page must carry them exactly.
  std::string png;
  for (int i = 0; i < 256; ++i) png += static_cast<char>(i);
  put(out / "fig_a.png", png);
  put(out / "front_qlaw.csv",
      "law,tof_days,propellant_kg,note\nqlaw,1.7,6.9,\"<script>alert(1)</script>\"\nqlaw,2.0,6.3,ok\n");
  put(out / "history.csv", "t_s,a_km\n0,7000\n10,7001\n20,7002\n");
  put(out / "budget.md", "| a | b |\n|---|---:|\n| x | 1 |\n");
  put(out / "summary.json",
      R"({"scenario":"demo","status":"completed","feasible":false,"delta_v_m_s":755.5,"phases":[1,2]})");
  put(out / "chaser.oem", "CCSDS_OEM_VERS = 3.0\nline 2\nline 3\n");
  put(out / "samples" / "c1.csv", "t_s,x_km\n0,1\n");
  put(d / "scenario.toml", "name = \"demo\" # <b>\n");
  put(d / "changed.toml", "changed after the run\n");
  const std::string toml_sha = lotus::studies::sha256_file_hex((d / "scenario.toml").string());
  nlohmann::json m = {{"command", "lotus run"},
                      {"lotus_version", "0.1.0"},
                      {"git_hash", "0123456789abcdef0123456789abcdef01234567"},
                      {"end_utc", "2026-12-21T20:52:36Z"},
                      {"run", {{"scenario", "demo"}, {"status", "completed"}}},
                      {"inputs",
                       {{{"role", "scenario"}, {"file", "scenario.toml"}, {"sha256", toml_sha}},
                        {{"role", "sweep"}, {"file", "changed.toml"}, {"sha256", std::string(64, '0')}},
                        {{"role", "cases"}, {"file", "gone.toml"}, {"sha256", std::string(64, '1')}}}},
                      {"outputs",
                       {{{"file", "fig_a.png"}, {"sha256", lotus::studies::sha256_hex(png)}, {"bytes", 256}},
                        {{"file", "budget.md"}, {"sha256", std::string(64, 'f')}, {"bytes", 1}},
                        {{"file", "lost.csv"}, {"sha256", std::string(64, 'e')}, {"bytes", 1}}}}};
  put(out / "manifest.json", m.dump(2));
  ReportOptions o;
  o.dir = out.string();
  ReportFacts f;
  const std::string h = build_report(o, &f);
  // The figure: one <img> whose data: URI is the base64 of the file's bytes.
  ASSERT_EQ(f.figures.size(), 1u);
  EXPECT_NE(h.find("src=\"data:image/png;base64," + base64_encode(png) + "\""), std::string::npos);
  // Every CSV has a table (sub-folders too); the front CSV also a scatter with its rows.
  EXPECT_EQ(f.tables, (std::vector<std::string>{"front_qlaw.csv", "history.csv", "samples/c1.csv"}));
  EXPECT_EQ(f.fronts, std::vector<std::string>{"front_qlaw.csv"});
  EXPECT_EQ(count(h, "<table class=\"data\""), 3u);
  EXPECT_NE(h.find("<div class=\"front\" data-file=\"front_qlaw.csv\" data-rows=\"2\""), std::string::npos);
  EXPECT_EQ(f.documents, std::vector<std::string>{"budget.md"});
  // No text of a file reaches the page unescaped.
  EXPECT_EQ(h.find("<script>alert"), std::string::npos);
  EXPECT_EQ(h.find("# <b>"), std::string::npos);
  EXPECT_NE(h.find("name = &quot;demo&quot; # &lt;b&gt;"), std::string::npos);
  // Inputs: shown only when the hash is the manifest's; a changed and a missing file are named.
  EXPECT_EQ(f.inputs_shown, std::vector<std::string>{"scenario.toml"});
  EXPECT_EQ(f.inputs_changed, std::vector<std::string>{"changed.toml"});
  EXPECT_EQ(f.inputs_missing, std::vector<std::string>{"gone.toml"});
  EXPECT_EQ(h.find("changed after the run\n"), std::string::npos);
  // Outputs: fig_a.png as recorded, budget.md changed, lost.csv missing.
  EXPECT_EQ(f.outputs_checked, 2u);
  EXPECT_EQ(f.outputs_changed, 1u);
  EXPECT_EQ(f.outputs_missing, 1u);
  // The header: scenario name, status and verdict; the key figures of summary.json.
  EXPECT_NE(h.find("<h1>demo</h1>"), std::string::npos);
  EXPECT_NE(h.find("status: completed"), std::string::npos);
  EXPECT_NE(h.find("verdict: not feasible"), std::string::npos);
  EXPECT_NE(h.find("<div class=\"k\">delta_v_m_s</div>"), std::string::npos);
  // The error element a browser test reads, and no address of the network anywhere.
  EXPECT_NE(h.find("<pre id=\"lotus-errors\" hidden></pre>"), std::string::npos);
  EXPECT_EQ(h.find("src=\"http"), std::string::npos);
  EXPECT_EQ(h.find("href=\"http"), std::string::npos);
  fs::remove_all(d);
}

TEST(ReportFolder, OcpManifestIsAManifestToo) {
  // `lotus ocp` writes manifest_ocp.json (it shares pareto's folder, studies/output/README.md).
  const fs::path d = fresh_dir("ocp");
  put(d / "manifest_ocp.json", R"({"command":"lotus ocp","run":{"scenario":"debris_chase"},"outputs":[]})");
  put(d / "front_optimal_control.csv", "tof_d,propellant_kg,status\n1.7,5.79,solve_succeeded\n");
  ReportOptions o;
  o.dir = d.string();
  ReportFacts f;
  const std::string h = build_report(o, &f);
  EXPECT_NE(h.find("<h3>manifest_ocp.json</h3>"), std::string::npos);
  EXPECT_NE(h.find("<h1>debris_chase</h1>"), std::string::npos);
  EXPECT_EQ(f.fronts, std::vector<std::string>{"front_optimal_control.csv"});
  fs::remove_all(d);
}

TEST(ReportFolder, AtMost200CsvTables) {
  // A batch of many cases writes one samples/<name>.csv each: the page shows 200 tables and says
  // how many more files there are (they are still listed under All files).
  const fs::path d = fresh_dir("many");
  put(d / "manifest.json", R"({"command":"lotus batch","outputs":[]})");
  for (int i = 0; i < 203; ++i) {
    std::string name = "c";  // (appends: GCC 12 -O3 flags "c" + std::string as -Wrestrict, a false positive)
    name += std::to_string(i);
    name += ".csv";
    put(d / "samples" / name, "t_s,x_km\n0,1\n");
  }
  ReportOptions o;
  o.dir = d.string();
  ReportFacts f;
  const std::string h = build_report(o, &f);
  EXPECT_EQ(f.tables.size(), 200u);
  EXPECT_EQ(count(h, "<table class=\"data\""), 200u);
  EXPECT_NE(h.find("3 more CSV files are not shown as tables (the first 200 are)"), std::string::npos);
  EXPECT_NE(h.find("<code>samples/c202.csv</code>"), std::string::npos);  // listed
  fs::remove_all(d);
}

TEST(ReportCommand, RefusesAnExistingPageUnlessOverwrite) {
  const fs::path d = fresh_dir("cmd");
  put(d / "manifest.json", R"({"command":"lotus batch","outputs":[]})");
  put(d / "cases.csv", "name,tof_s,propellant_kg\na,1,2\n");
  ReportOptions o;
  o.dir = d.string();
  std::ostringstream log;
  EXPECT_EQ(report_command(o, log), 0);
  std::cout << log.str();
  ASSERT_TRUE(fs::exists(d / "report.html"));
  const auto first = fs::file_size(d / "report.html");
  try {
    report_command(o, log);
    ADD_FAILURE() << "an existing page was replaced without --overwrite";
  } catch (const lotus::InputError& e) {
    EXPECT_EQ(e.field(), "--out");
    EXPECT_NE(std::string(e.what()).find("report.html"), std::string::npos);
  }
  o.overwrite = true;
  EXPECT_EQ(report_command(o, log), 0);
  // The page leaves itself out: the second page is the first one again, byte count equal.
  EXPECT_EQ(fs::file_size(d / "report.html"), first);
  fs::remove_all(d);
}

}  // namespace
