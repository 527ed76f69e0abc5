// keelson/lti/reduction.hpp: removing states by truncation or residualisation.
//
//   auto r = keelson::lti::balred(plant, 4, keelson::lti::Reduction::MatchDc);  // keeps G(0)
//   StateSpace s = keelson::lti::modred(plant, {2, 3});   // residualise states 3 and 4
//
// Truncate drops states; MatchDc residualises them (singular perturbation: their derivatives,
// in discrete time their increments, set to zero and solved for), which keeps the DC gain G(0)
// (discrete G(1)) exactly (MATLAB's modred/balred 'MatchDC'; Liu & Anderson 1989, "Singular
// perturbation approximation of balanced systems", Int. J. Control 50(4)).
#pragma once

#include <vector>

#include "keelson/lti/lti.hpp"

namespace keelson::lti {

enum class Reduction { Truncate, MatchDc };

// balred(sys, order) of lti.hpp with the choice of method: MatchDc residualises the discarded
// balanced states instead of truncating them (the same error bound 2 * sum of the discarded
// Hankel singular values, G(0) preserved, a nonzero D even for a strictly proper model).
BalancedReduction balred(const StateSpace& sys, int order, Reduction method);

// Frequency-weighted balanced truncation (Enns 1984, "Model reduction with balanced
// realizations: an error bound and a frequency weighted generalization", 23rd IEEE CDC): the
// states balanced for the controllability Gramian of G V and the observability Gramian of W G
// (their blocks of G's states), so that the error W (G - G_r) V is small where the weights are
// large. input_weight V (inputs x inputs) and output_weight W (outputs x outputs) are stable,
// of the model's sample time; null is the identity (both null: balred). hankel_singular_values
// are the weighted ones; error_bound is NaN: there is no a-priori bound, and with two-sided
// weights the reduced model may even be unstable (check it).
BalancedReduction balred_weighted(const StateSpace& sys, int order, const StateSpace* input_weight,
                                  const StateSpace* output_weight);

// Removes the states with indices `eliminate` (0-based, into sys.states) of the model AS GIVEN,
// by truncation (the submatrices of the kept states) or residualisation (MatchDc, the default as
// in MATLAB's modred; NumericalError if the eliminated states hold an integrator, A22 singular;
// discrete: A22 - I). The kept states keep their names. Meaningful on a balanced or a modal
// realisation, where the eliminated states are the weak or the fast ones.
StateSpace modred(const StateSpace& sys, const std::vector<int>& eliminate,
                  Reduction method = Reduction::MatchDc);

}  // namespace keelson::lti
