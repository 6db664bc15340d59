#include "studies/sweep/sweep_command.hpp"

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <optional>
#include <limits>
#include <charconv>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <thread>
#include <toml++/toml.h>

#include "core/errors/input_error.hpp"
#include "core/version/version.hpp"
#include "studies/output/sha256.hpp"
#include "studies/output/build_info.hpp"
#include "studies/store/case_key.hpp"
#include "studies/mission/mission_runner.hpp"
#include "studies/scenario/scenario_file.hpp"
#include "studies/scenario/toml_text.hpp"
#include "studies/sweep/designs.hpp"
#include "studies/report/csv.hpp"
#include "studies/output/atomic_write.hpp"
#include "studies/output/manifest.hpp"
#include "studies/output/output_folder.hpp"

namespace lotus::studies {

namespace {
namespace fs = std::filesystem;

using Parameter = SweepParameter;

using toml_text::text_of;

// Not toml_reader::Table::number: the sweep file keeps its own short messages ("must be a number").
double number(const toml::node& n, const std::string& where, const std::string& field) {
  if (const auto* f = n.as_floating_point()) return f->get();
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  throw InputError(where, field, text_of(n), "must be a number");
}

// Typed values of the sweep file: a key of the wrong type is an error naming it (never ignored).
std::optional<std::string> string_key(const toml::table& doc, const std::string& key, const std::string& path,
                                      const std::string& valid) {
  const toml::node* n = doc.get(key);
  if (!n) return std::nullopt;
  if (const auto* s = n->as_string()) return s->get();
  throw InputError(path, key, text_of(*n), "must be a string: " + valid);
}
std::optional<bool> bool_key(const toml::table& doc, const std::string& key, const std::string& path) {
  const toml::node* n = doc.get(key);
  if (!n) return std::nullopt;
  if (const auto* b = n->as_boolean()) return b->get();
  throw InputError(path, key, text_of(*n), "must be true or false");
}
/// An integer in [lo, hi]: a TOML integer, or a float with an integral value (1e3), range
/// checked before any conversion (1e12 is not read as -2147483648, 2.7 not as 2).
std::int64_t integer_key(const toml::node& n, const std::string& path, const std::string& field, std::int64_t lo,
                         std::int64_t hi) {
  const std::string valid = fmt::format("must be an integer in {} ... {}", lo, hi);
  if (const auto* i = n.as_integer()) {
    if (i->get() < lo || i->get() > hi) throw InputError(path, field, text_of(n), valid);
    return i->get();
  }
  if (const auto* f = n.as_floating_point()) {
    const double v = f->get();
    if (!(v >= double(lo) && v <= double(hi)) || v != std::floor(v)) throw InputError(path, field, text_of(n), valid);
    return static_cast<std::int64_t>(v);
  }
  throw InputError(path, field, text_of(n), valid);
}

}  // namespace

SweepFile parse_sweep_file(std::string_view text, const std::string& path) {
  toml::table doc;
  try {
    doc = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(path, "line " + std::to_string(e.source().begin.line), "", std::string(e.description()));
  }
  const toml_text::Keys keys{"scenario",     "design",        "samples", "seed",     "forces",
                             "alternatives", "capture_sweep", "threads", "parameter"};
  for (const auto& [k, v] : doc)
    if (!toml_text::contains(keys, k.str()))
      throw InputError(path, std::string(k.str()), text_of(v),
                       "not a key of a sweep file; valid: scenario, design, "
                       "samples, seed, forces, alternatives, capture_sweep, "
                       "threads, [[parameter]]");
  SweepFile s;
  const auto scen = string_key(doc, "scenario", path, "the scenario file, relative to this file");
  if (!scen) throw InputError(path, "scenario", "missing", "the scenario file (a string, relative to this file)");
  s.scenario_path = (fs::path(path).parent_path() / *scen).string();
  if (auto d = string_key(doc, "design", path, "full-factorial, lhs or sobol")) s.design = *d;
  if (s.design != "full-factorial" && s.design != "lhs" && s.design != "sobol")
    throw InputError(path, "design", s.design, "full-factorial, lhs or sobol");
  if (doc.contains("samples"))
    s.samples = static_cast<int>(integer_key(*doc.get("samples"), path, "samples", 1, 1000000));
  if (s.design != "full-factorial" && (s.samples < 1 || s.samples > 1000000))
    throw InputError(path, "samples", std::to_string(s.samples), "an integer 1..1000000 for lhs and sobol");
  if (doc.contains("seed"))
    s.seed = static_cast<std::uint64_t>(
        integer_key(*doc.get("seed"), path, "seed", 0, std::numeric_limits<std::int64_t>::max()));
  if (auto f = string_key(doc, "forces", path, "a force preset: two-body | j2 | j2-drag | zonal | medium | hpop"))
    s.forces = *f;
  if (auto a = bool_key(doc, "alternatives", path)) s.alternatives = *a;
  if (auto c = bool_key(doc, "capture_sweep", path)) s.capture_sweep = *c;
  if (doc.contains("threads")) s.threads = static_cast<int>(integer_key(*doc.get("threads"), path, "threads", 0, 4096));
  if (doc.contains("parameter") && !doc.get("parameter")->is_array_of_tables())
    throw InputError(path, "parameter", text_of(*doc.get("parameter")), "[[parameter]] tables (an array of tables)");
  const toml::array* params = doc["parameter"].as_array();
  if (!params || params->empty()) throw InputError(path, "parameter", "missing", "at least one [[parameter]] table");
  for (std::size_t i = 0; i < params->size(); ++i) {
    const std::string at = fmt::format("parameter[{}]", i);
    const toml::table* t = params->get(i)->as_table();
    if (!t) throw InputError(path, at, "not a table", "[[parameter]] tables");
    for (const auto& [k, v] : *t)
      if (k.str() != "path" && k.str() != "values" && k.str() != "range")
        throw InputError(path, at + "." + std::string(k.str()), text_of(v),
                         "not a key of [[parameter]]; valid: path, values, range");
    Parameter p;
    if (t->contains("path") && !t->get("path")->is_string())
      throw InputError(path, at + ".path", text_of(*t->get("path")),
                       "must be a string: a TOML path of the scenario, e.g. target.mass_kg");
    const auto pp = (*t)["path"].value<std::string>();
    if (!pp || pp->empty())
      throw InputError(path, at + ".path", "missing", "a TOML path of the scenario, e.g. target.mass_kg");
    p.path = *pp;
    if (s.design == "full-factorial") {
      if (t->contains("values") && !t->get("values")->is_array())
        throw InputError(path, at + ".values", text_of(*t->get("values")),
                         "a non-empty array of numbers (full-factorial)");
      const toml::array* v = (*t)["values"].as_array();
      if (!v || v->empty())
        throw InputError(path, at + ".values", "missing", "a non-empty array of numbers (full-factorial)");
      for (std::size_t j = 0; j < v->size(); ++j)
        p.values.push_back(number(*v->get(j), path, fmt::format("{}.values[{}]", at, j)));
    } else {
      const toml::array* r = (*t)["range"].as_array();
      if (!r || r->size() != 2) throw InputError(path, at + ".range", "missing", "[lower, upper] for lhs and sobol");
      p.lo = number(*r->get(0), path, at + ".range[0]");
      p.hi = number(*r->get(1), path, at + ".range[1]");
      if (!(p.lo < p.hi) || !std::isfinite(p.lo) || !std::isfinite(p.hi))
        throw InputError(path, at + ".range", fmt::format("[{}, {}]", p.lo, p.hi), "finite with lower < upper");
    }
    s.parameters.push_back(p);
  }
  return s;
}

namespace {

SweepFile read_sweep_file(const std::string& path) {
  std::error_code ec;
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open() || fs::is_directory(path, ec))
    throw InputError(path, "file", path, "a readable TOML file (it cannot be opened)");
  std::stringstream text;
  text << in.rdbuf();
  return parse_sweep_file(text.str(), path);
}

/// What set_path found at the path before it wrote.
struct PathSet {
  bool existed = false;  ///< the key was in the document (else it was added)
  bool integer = false;  ///< it held an integer (the value was rounded)
};

/// Sets the scalar at `path` ("a.b", "phase[2].key", "phase[chase].law.eta_min") in the TOML
/// document; an integer stays an integer (rounded). Throws InputError naming the path.
PathSet set_path(toml::table& doc, const std::string& path, double value, const std::string& where) {
  toml::table* t = &doc;
  std::string rest = path;
  while (true) {
    const std::size_t dot = rest.find('.');
    std::string seg = rest.substr(0, dot);
    const bool last = dot == std::string::npos;
    const std::size_t br = seg.find('[');
    if (br != std::string::npos) {
      if (last || seg.back() != ']') throw InputError(where, "path", path, "name[index].key or name[phase name].key");
      const std::string name = seg.substr(0, br), sel = seg.substr(br + 1, seg.size() - br - 2);
      toml::array* arr = (*t)[name].as_array();
      if (!arr) throw InputError(where, "path", path, "'" + name + "' is not an array of tables in the scenario");
      toml::table* found = nullptr;
      const bool numeric = !sel.empty() && std::all_of(sel.begin(), sel.end(), [](char c) {
        return std::isdigit(static_cast<unsigned char>(c));
      });
      // An index is read without std::stoul (which throws a bare "stoul" past 2^64): one too
      // long for any array is simply not found.
      std::size_t index = std::numeric_limits<std::size_t>::max();
      if (numeric) std::from_chars(sel.data(), sel.data() + sel.size(), index);
      for (std::size_t i = 0; i < arr->size(); ++i) {
        toml::table* e = arr->get(i)->as_table();
        if (!e) continue;
        if ((numeric && index == i) || (!numeric && (*e)["name"].value<std::string>() == sel)) found = e;
      }
      if (!found)
        throw InputError(where, "path", path,
                         fmt::format("no element '{}' of {}: an index 0 ... {} or the name of one", sel, name,
                                     arr->empty() ? 0 : arr->size() - 1));
      t = found;
    } else if (last) {
      const toml::node* old = t->get(seg);
      const PathSet found_as{old != nullptr, old && old->is_integer()};
      if (found_as.integer)
        t->insert_or_assign(seg, static_cast<std::int64_t>(std::llround(value)));
      else
        t->insert_or_assign(seg, value);
      return found_as;
    } else {
      if (!t->contains(seg)) t->insert(seg, toml::table{});
      t = (*t)[seg].as_table();
      if (!t) throw InputError(where, "path", path, "'" + seg + "' is not a table in the scenario");
    }
    rest = rest.substr(dot + 1);
  }
}

/// The command that continues this run (printed when a signal stops it).
std::string resume_command(const SweepOptions& opt, const std::string& dir) {
  std::vector<std::string> w;
  if (opt.distributor) w = {"mpirun", "-n", std::to_string(opt.distributor->ranks())};
  for (const std::string& x :
       {opt.program, std::string("sweep"), opt.file, std::string("--out"), dir, std::string("--resume")})
    w.push_back(x);
  if (opt.threads) w.insert(w.end(), {"--threads", std::to_string(*opt.threads)});
  if (opt.shard) w.insert(w.end(), {"--shard", opt.shard->text()});
  if (opt.distributor) w.push_back("--mpi");
  if (opt.json) w.push_back("--json");
  return shell_command(w);
}

}  // namespace

int sweep_command(const SweepOptions& opt, std::ostream& out, std::ostream& err) {
  const SweepFile sf = read_sweep_file(opt.file);
  std::ifstream in(sf.scenario_path);
  if (!in) throw InputError(opt.file, "scenario", sf.scenario_path, "a readable scenario file");
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string base_text = buf.str();
  const Scenario base = parse_scenario(base_text, sf.scenario_path);  // the base must be valid
  toml::table base_doc = toml::parse(base_text, sf.scenario_path);
  // Every parameter path must exist in (or be addable to) the scenario: try it once on the base.
  // A key the file does not have yet is added and the scenario read once, so that a path the
  // scenario does not take (a typo) is one error here, not an "invalid" row for every case.
  std::vector<bool> integer_valued;
  for (std::size_t j = 0; j < sf.parameters.size(); ++j) {
    const Parameter& p = sf.parameters[j];
    toml::table probe = base_doc;
    const PathSet ps = set_path(probe, p.path, sf.design == "full-factorial" ? p.values.front() : p.lo, opt.file);
    integer_valued.push_back(ps.integer);
    if (!ps.existed) {
      std::ostringstream text;
      text << probe;
      parse_scenario(text.str(), fmt::format("{}: parameter[{}].path {}", opt.file, j, p.path));
    }
  }
  // The cases.
  const std::size_t d = sf.parameters.size();
  std::vector<std::vector<double>> cases;
  if (sf.design == "full-factorial") {
    std::vector<int> levels;
    for (const Parameter& p : sf.parameters) levels.push_back(static_cast<int>(p.values.size()));
    for (const auto& idx : full_factorial(levels)) {
      std::vector<double> c(d);
      for (std::size_t j = 0; j < d; ++j) c[j] = sf.parameters[j].values[static_cast<std::size_t>(idx[j])];
      cases.push_back(c);
    }
  } else {
    const auto unit = sf.design == "lhs" ? latin_hypercube(sf.samples, static_cast<int>(d), sf.seed)
                                         : sobol_scrambled(sf.samples, static_cast<int>(d), sf.seed);
    for (const auto& u : unit) {
      std::vector<double> c(d);
      for (std::size_t j = 0; j < d; ++j)
        c[j] = sf.parameters[j].lo + u[j] * (sf.parameters[j].hi - sf.parameters[j].lo);
      cases.push_back(c);
    }
  }
  // An integer key is flown rounded: the row shows the value flown.
  for (auto& c : cases)
    for (std::size_t j = 0; j < d; ++j)
      if (integer_valued[j]) c[j] = static_cast<double>(std::llround(c[j]));
  const std::string dir = opt.out_dir.empty() ? "results/" + fs::path(opt.file).stem().string() : opt.out_dir;
  // Columns: the case, the parameters, the totals, then per phase of the base scenario.
  std::string header = "case";
  for (const Parameter& p : sf.parameters) header += fmt::format(",{}", csv_field(p.path));
  header += ",status,feasible,delta_v_m_s,propellant_kg,total_impulse_n_s";
  for (const PhaseSpec& ph : base.phases) header += fmt::format(",{0}.delta_v_m_s,{0}.duration_s,{0}.outcome", ph.name);

  // Each case's resolved scenario (the canonical input of its key; studies/store/case_key.hpp)
  // and the options that change its result.
  const std::string forces = sf.forces.value_or(base.propagator.forces);
  // a TLE or a TEME state needs the EOP table
  const bool with_tle = !base.chaser.orbit.is_elements() || !base.target.orbit.is_elements();
  const std::vector<DataFileHash> data = data_file_hashes(data_files_of_preset(forces, with_tle));
  const std::string options_text = fmt::format("options forces={} alternatives={} capture_sweep={}\n",
                                               sf.forces.value_or("(scenario)"), sf.alternatives, sf.capture_sweep);
  std::vector<std::string> texts(cases.size()), setup_errors(cases.size()), keys(cases.size());
  for (std::size_t k = 0; k < cases.size(); ++k) {
    try {
      toml::table doc = base_doc;
      for (std::size_t j = 0; j < d; ++j) set_path(doc, sf.parameters[j].path, cases[k][j], opt.file);
      texts[k] = canonical_toml(doc);
    } catch (const InputError& e) {
      setup_errors[k] = e.what();
    }
    // The index is part of the input: two cases of equal values (a repeated level) are two rows.
    keys[k] = case_key("sweep",
                       fmt::format("case {}\n", k) + (setup_errors[k].empty() ? texts[k] : "error " + setup_errors[k]) +
                           "\n" + options_text,
                       data);
  }
  StudyDescription study;
  study.command = "sweep";
  study.keys = keys;
  study.shard = opt.shard.value_or(Shard{});
  study.fields["version"] = std::string(version());
  study.fields["sweep.header"] = header;
  // The code: a resumed run must be flown by the build that began it (a dirty tree's edits since
  // then are not seen: the hash is the commit's).
  study.fields["git"] = std::string(build_info().git_hash) + (build_info().git_dirty == "true" ? "+dirty" : "");
  for (const DataFileHash& h : data) study.fields["data." + h.name] = h.sha256;
  {
    // The study's input: the sweep's canonical description (design, parameters, cases) and the
    // base scenario's canonical text; the message on a refused resume names it as "input".
    std::string all = canonical_toml(base_doc) + options_text + "design " + sf.design + "\n";
    for (const auto& c : cases) {
      for (double v : c) all += fmt::format("{} ", v);
      all += "\n";
    }
    study.fields["input"] = sha256_hex(all);
  }

  auto run_case = [&](std::size_t k) -> std::string {
    std::string row = std::to_string(k);
    for (double v : cases[k]) row += fmt::format(",{}", v);
    bool ok = false;
    try {
      if (!setup_errors[k].empty()) throw InputError(opt.file, "case " + std::to_string(k), "", setup_errors[k]);
      Scenario sc = parse_scenario(texts[k], fmt::format("{} (case {})", sf.scenario_path, k));
      if (!sf.capture_sweep) sc.sweep = {};
      RunOptions ro;
      ro.forces = sf.forces;
      ro.alternatives = sf.alternatives;
      const MissionResult r = run_mission(sc, ro);
      ok = r.status == "completed";
      row += fmt::format(",{},{},{},{},{}", csv_field(r.status), r.feasible ? "true" : "false", r.dv_m_s,
                         r.propellant_kg, r.total_impulse_n_s);
      for (const PhaseSpec& ph : base.phases) {
        const auto it =
            std::find_if(r.phases.begin(), r.phases.end(), [&](const PhaseResult& p) { return p.name == ph.name; });
        if (it == r.phases.end())
          row += ",,,";
        else
          row += fmt::format(",{},{},{}", it->dv_m_s, it->t_end_s - it->t_start_s, csv_field(it->outcome));
      }
    } catch (const InputError& e) {
      row += fmt::format(",{},false,,,", csv_field(fmt::format("invalid: {}", e.what())));
      for (std::size_t j = 0; j < base.phases.size(); ++j) row += ",,,";
    } catch (const std::exception& e) {
      row += fmt::format(",{},false,,,", csv_field(fmt::format("failed: {}", e.what())));
      for (std::size_t j = 0; j < base.phases.size(); ++j) row += ",,,";
    }
    return std::string(ok ? "1" : "0") + "\n" + row;  // payload: completed flag, the CSV row
  };
  const int threads = opt.threads.value_or(sf.threads);
  const int n_threads = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Before any case runs: the folder writable, locked for this run, no earlier files unless
  // --overwrite / --resume (studies/output/output_folder.hpp). Under --mpi the ranks share the
  // folder, so the store's own checks (run_study) guard it instead.
  std::optional<OutputFolder> folder;
  if (!opt.distributor)
    folder.emplace(dir, folder_mode(opt.overwrite, opt.resume, "lotus sweep"), "sweep",
                   std::vector<std::string>{"sweep.csv", "sweep.csv.partial", kStoreFile,
                                            std::string(kStoreFile) + "-wal", std::string(kStoreFile) + "-shm"});
  Manifest manifest("sweep");
  manifest.add_input("sweep", opt.file);
  manifest.add_input("scenario", sf.scenario_path);
  // The data files the cases read (those of the forces override when there is one).
  for (const DataFileHash& h : data) manifest.add_data_file(h.name);
  if (sf.design != "full-factorial") manifest.set_seed(sf.design, static_cast<unsigned long long>(sf.seed));
  manifest.set_threads(n_threads);
  RunStudyOptions ro;
  ro.dir = dir;
  ro.resume = opt.resume;
  ro.progress = opt.progress;
  ro.json_progress = opt.json_progress;
  ro.distributor = opt.distributor;
  ro.threads = n_threads;
  // Under MPI a request brings a block of two cases per thread; here cases run in parallel, one
  // commit each.
  ro.block_cases = opt.distributor ? static_cast<std::size_t>(2 * n_threads) : 1;
  ro.resume_command = resume_command(opt, dir);
  ro.label = "sweep";
  return run_study(
      study, ro,
      [&](const std::vector<std::size_t>& block) {
        std::vector<std::string> out(block.size());
        tbb::parallel_for(std::size_t(0), block.size(), [&](std::size_t i) { out[i] = run_case(block[i]); });
        return out;
      },
      [&](const std::map<std::string, std::string>& meta, const std::vector<StoredCase>& rows, std::ostream& msg) {
        // Called on the root with every case of the study (or of the shard) stored.
        std::size_t failed = 0;
        for (const StoredCase& c : rows) failed += c.payload.compare(0, 2, "1\n") != 0;
        if (!study.shard.whole()) {
          msg << fmt::format(
              "sweep {} shard {}: {} of {} cases ({}), {} failed; {}/{} (join the shards with lotus merge OUT "
              "SHARD_DIR...)\n",
              opt.file, study.shard.text(), rows.size(), cases.size(), sf.design, failed, dir, kStoreFile);
          return failed > 0 ? 1 : 0;
        }
        write_sweep_outputs(dir, meta, rows);
        if (folder) {
          folder->record("sweep.csv");
          manifest.details() = {{"design", sf.design}, {"cases", cases.size()}, {"failed", failed}};
          manifest.write(*folder);  // last
        }
        if (opt.json) {
          msg << nlohmann::json{{"sweep", opt.file},        {"scenario", sf.scenario_path},       {"design", sf.design},
                                {"cases", cases.size()},    {"completed", cases.size() - failed}, {"failed", failed},
                                {"csv", dir + "/sweep.csv"}}
                     .dump(2)
              << "\n";
        } else {
          msg << fmt::format("sweep {}: {} cases ({}), {} failed; {}/sweep.csv\n", opt.file, cases.size(), sf.design,
                             failed, dir);
        }
        return failed > 0 ? 1 : 0;
      },
      out, err);
}

std::size_t write_sweep_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                                const std::vector<StoredCase>& rows) {
  std::size_t i = 0;
  return write_sweep_outputs(dir, meta, [&](StoredCase& c) {
    if (i == rows.size()) return false;
    c = rows[i++];
    return true;
  });
}

std::size_t write_sweep_outputs(const std::string& dir, const std::map<std::string, std::string>& meta,
                                const std::function<bool(StoredCase&)>& next) {
  const auto h = meta.find("sweep.header");
  if (h == meta.end()) throw std::runtime_error("results store of " + dir + ": no sweep.header (not a sweep store)");
  std::size_t failed = 0;
  // Atomic and checked (studies/output/atomic_write.hpp): a full disk is an OutputError naming
  // the file; a good sweep.csv is never replaced by a truncated one. Written as the rows come.
  AtomicFile f(dir + "/sweep.csv");
  f.append(h->second);
  f.append("\n");
  StoredCase c;
  while (next(c)) {
    failed += c.payload.compare(0, 2, "1\n") != 0;
    f.append(std::string_view(c.payload).substr(2));
    f.append("\n");
  }
  f.commit();
  return failed;
}

}  // namespace lotus::studies
