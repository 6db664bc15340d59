#pragma once
// One law spec: the guidance law a leg or a batch case flies, with all its settings, as one value
// type (a std::variant with one alternative per law), read by ONE TOML reader for the scenario's
// [phase.law] and the batch file's law tables (studies/scenario/law_tables.hpp), and mapped to
// what core flies by ONE overload set, core_law (below). Commands pick a law by the variant
// (std::visit, with_core_law), never by comparing names.
//
//   alternative        name (file)       what core flies
//   QLawSpec           "qlaw"            QLaw (core/guidance/qlaw.hpp), the Q-law in modified
//                                        equinoctial elements: QLawConfig field for field
//   QLawKeplerianSpec  "qlaw-keplerian"  QLawKeplerian (core/guidance/qlaw_keplerian.hpp),
//                                        Petropoulos's Q-law in classical elements
//   DagSpec            "dag"             Dag (core/guidance/dag.hpp): DagParams
//   KlueverSpec        "kluever"         Kluever (core/guidance/kluever.hpp): KlueverParams
//   CoastSpec          "coast"           CoastLaw (studies/batch/coast_law.hpp): never thrusts
//
// Adding a law: its core header, one alternative here (with core_law and law_name), its table in
// law_tables.cpp, its rows in docs/file_formats.md (core/guidance/README.md, the recipe).
#include <array>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "core/guidance/dag.hpp"
#include "core/guidance/kluever.hpp"
#include "core/guidance/qlaw.hpp"
#include "core/guidance/qlaw_keplerian.hpp"
#include "studies/batch/coast_law.hpp"

namespace lotus::studies {

struct QLawSpec {
  QLawConfig config{};
};
struct QLawKeplerianSpec {
  QLawKeplerianConfig config{};
};
struct DagSpec {
  DagParams params{};
};
struct KlueverSpec {
  KlueverParams params{};
};
struct CoastSpec {
  double mu_km3_s2 = 1.0;
};

/// The law spec (the first alternative, the Q-law, is the default-constructed one).
using LawSettings = std::variant<QLawSpec, QLawKeplerianSpec, DagSpec, KlueverSpec, CoastSpec>;

inline std::string_view law_name(const QLawSpec&) { return "qlaw"; }
inline std::string_view law_name(const QLawKeplerianSpec&) { return "qlaw-keplerian"; }
inline std::string_view law_name(const DagSpec&) { return "dag"; }
inline std::string_view law_name(const KlueverSpec&) { return "kluever"; }
inline std::string_view law_name(const CoastSpec&) { return "coast"; }
inline std::string_view law_name(const LawSettings& s) {
  return std::visit([](const auto& x) { return law_name(x); }, s);
}

/// The laws whose table a scenario's [phase.law] gave (studies/scenario/law_tables.hpp), each
/// read over the phase's shorthand; at most one per law.
struct LawTables {
  std::vector<LawSettings> laws;
  const LawSettings* find(std::string_view name) const {
    for (const LawSettings& l : laws)
      if (law_name(l) == name) return &l;
    return nullptr;
  }
};

/// Every law's name, in the variant's order (the valid values of `law` in a batch file).
inline constexpr std::array<std::string_view, std::variant_size_v<LawSettings>> kLawNames = {"qlaw", "qlaw-keplerian",
                                                                                             "dag", "kluever", "coast"};

/// The spec of the law named `name` with its core defaults; false where no law has that name.
/// The one place a law name becomes a law.
inline bool law_of_name(std::string_view name, LawSettings& out) {
  if (name == "qlaw") return out = QLawSpec{}, true;
  if (name == "qlaw-keplerian") return out = QLawKeplerianSpec{}, true;
  if (name == "dag") return out = DagSpec{}, true;
  if (name == "kluever") return out = KlueverSpec{}, true;
  if (name == "coast") return out = CoastSpec{}, true;
  return false;
}

/// Whether the law thrusts at all (needs a thruster and a dry mass).
inline bool thrusts(const LawSettings& s) { return !std::holds_alternative<CoastSpec>(s); }

/// The gravitational parameter the law works with.
inline void set_mu(LawSettings& s, double mu_km3_s2) {
  std::visit(
      [&](auto& x) {
        if constexpr (requires { x.config.mu_km3_s2; })
          x.config.mu_km3_s2 = mu_km3_s2;
        else if constexpr (requires { x.params.mu_km3_s2; })
          x.params.mu_km3_s2 = mu_km3_s2;
        else
          x.mu_km3_s2 = mu_km3_s2;
      },
      s);
}

// ---- what core flies: one function per alternative (the constructors check the settings) ----

inline QLaw core_law(const QLawSpec& s) { return QLaw(s.config); }
inline QLawKeplerian core_law(const QLawKeplerianSpec& s) { return QLawKeplerian(s.config); }
inline Dag core_law(const DagSpec& s) { return Dag(s.params); }
inline Kluever core_law(const KlueverSpec& s) { return Kluever(s.params); }
inline CoastLaw core_law(const CoastSpec& s) { return CoastLaw{s.mu_km3_s2}; }

/// f(core_law(alternative)) for the alternative `s` holds: f is instantiated for every law (a
/// generic lambda), so a command is written once for all of them.
template <class F>
decltype(auto) with_core_law(const LawSettings& s, F&& f) {
  return std::visit([&](const auto& x) -> decltype(auto) { return f(core_law(x)); }, s);
}

}  // namespace lotus::studies
