#pragma once
// `lotus pareto --resume` (studies/store/journal.hpp, studies/store/README.md): what the results
// store of a pareto run holds and how it is described.
//
// Records, in the order run_pareto finishes them:
//   "<law> generation <g>": NSGA-II's generation g of that law (0: the initial population): the
//     decision vectors it asked for and the legs flown for them (every field the outputs and the
//     search read, doubles bit for bit);
//   "eps round <r>": round r of the epsilon-constraint searches in lockstep: each request's search
//     and decision vector, and its leg.
// On --resume run_pareto runs again from the start and takes each stored record instead of
// flying its legs (the decision vectors asked for must equal the stored ones, bit for bit, else
// the run stops with an error): NSGA-II's selection and variation, re-run from its seed on the
// stored objectives, reach the same population and RNG state, and COBYLA the same iterates, so
// the run goes on from the first generation or round the store does not hold, and writes the
// outputs of one uninterrupted run.
//
// The description (compared on --resume; a difference is refused naming it): the canonical
// scenario (toml++'s serialisation of the file's values), every option that changes a result
// (laws, population, generations, seed, eps points and budget, hypervolume reference, the Q-law's
// node, thrust and delay ranges, forces), the lotus version, the git commit of the build and the
// hashes of the data files the forces read. The thread count is not in it: results are by index
// whatever the threads.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "studies/pareto/pareto_command.hpp"

namespace lotus::studies {

/// The store's description of this pareto study (reads the scenario file).
std::map<std::string, std::string> pareto_store_meta(const ParetoOptions& opt);

/// A generation: the decision vectors (back to back) and their legs.
std::string encode_generation(const std::vector<double>& xs, const std::vector<ParetoLeg>& legs);
/// Decodes a generation's record; throws std::runtime_error when `xs` (this run's decision
/// vectors) differ from the stored ones bit for bit.
std::vector<ParetoLeg> decode_generation(const std::string& payload, const std::vector<double>& xs,
                                         const std::string& label);

/// An epsilon-search round: each request (task, x) and its leg.
struct EpsRoundEntry {
  std::size_t task = 0;
  std::vector<double> x;
};
std::string encode_eps_round(const std::vector<EpsRoundEntry>& requests, const std::vector<ParetoLeg>& legs);
/// As decode_generation: the requests must equal the stored ones.
std::vector<ParetoLeg> decode_eps_round(const std::string& payload, const std::vector<EpsRoundEntry>& requests,
                                        const std::string& label);

}  // namespace lotus::studies
