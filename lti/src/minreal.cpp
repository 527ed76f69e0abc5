// Minimal realisation by orthogonal staircase projections (lti.hpp: minreal).
//
// The controllable subspace is built one Krylov block at a time, each block orthonormalised
// against the previous ones with an SVD rank decision (the staircase form of Van Dooren 1981,
// "The generalized eigenstructure problem in linear system theory", IEEE TAC 26(1)). Projecting
// on it removes the uncontrollable part; the same on the dual (A^T, C^T) removes the
// unobservable part. Both projections are orthogonal, so they are backward stable.
//
// Rank decisions need a well-scaled model: the companion form of 1/(1e-10 s^2 + s + 1) has
// A entries of 1e10 beside B = e_1, so a tolerance times max(||A||, ||B||) declared even B
// rank-deficient (issue #27: zero states, D = 0). The projections therefore run on the
// balanced model (diagonal power-of-2 state scaling, lti_balance.cpp), and each Krylov block
// is judged against the matrix that produced it: the first block B against ||B||, every later
// block A V_k (V_k orthonormal) against ||A|| (the staircase tolerances of Varga 1981,
// "Numerically stable algorithm for standard controllability form determination",
// Electronics Letters 17(2)). On the dual, C plays B's part with its own norm.
//
// Two steps come before any rank decision, because an orthogonal projection has backward error
// eps ||A|| and a stiff mode (-1e10) would otherwise blur a slow one (-3) 1e-4 wrong:
//  - the structural reduction (MATLAB's sminreal): a state that no input reaches, or that
//    reaches no output, through the nonzero pattern of (A, B, C) is exactly uncontrollable or
//    unobservable whatever the values, and is dropped by selection;
//  - the modal split: the blocks that A leaves uncoupled (its pattern's connected components,
//    as ss() of a transfer matrix builds them, one per entry) are grouped by their spectra, and
//    each group is reduced on its own. By the PBH test an eigenvalue that belongs to one group
//    only is controllable (observable) in the whole model exactly when it is in its group, so
//    the minimal realisation of the whole is the direct sum of the groups' (the PBH rank test,
//    Hautus 1969, applied to a block-diagonal A). Blocks with eigenvalues closer than a
//    relative radius share a group, where a common mode can cancel between them.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>
#include <vector>

#include "internal.hpp"
#include "keelson/lti/internal/staircase.hpp"
#include "keelson/lti/lti.hpp"

namespace keelson::lti {

namespace internal {

using Eigen::Index;
using Eigen::MatrixXd;

// Orthonormal basis of span[B, A B, A^2 B, ...]: the first block's rank relative to ||B||, the
// later blocks' relative to ||A|| (each is A times an orthonormal basis).
MatrixXd controllable_basis(const MatrixXd& A, const MatrixXd& B, double tol) {
  const Index n = A.rows();
  double scale = B.norm();
  MatrixXd V(n, 0);
  MatrixXd W = B;
  while (V.cols() < n && W.cols() > 0 && scale > 0.0) {  // no inputs: nothing is reachable
    W -= V * (V.transpose() * W);                        // the part not yet in the basis
    const Eigen::JacobiSVD<MatrixXd> svd(W, Eigen::ComputeThinU);
    const Index r = detail::numerical_rank(svd.singularValues(), tol, scale);
    scale = A.norm();
    if (r == 0) break;
    MatrixXd grown(n, V.cols() + r);
    grown << V, svd.matrixU().leftCols(r);
    V = grown;
    W = A * svd.matrixU().leftCols(r);
  }
  return V;
}

}  // namespace internal

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using internal::controllable_basis;
using Indices = std::vector<Index>;

// If the basis spans coordinate axes only (every row of V has norm 0 or 1), the indices of
// those axes: then the reduction is a selection of the original, named, states.
Indices coordinate_axes(const MatrixXd& V) {
  Indices axes;
  for (Index i = 0; i < V.rows(); ++i) {
    const double norm = V.row(i).norm();
    if (std::abs(norm - 1.0) < 1e-12)
      axes.push_back(i);
    else if (norm > 1e-12)
      return {};
  }
  return axes;
}

// The states `axes` of sys, as given (names and units kept).
StateSpace select_states(const StateSpace& sys, const Indices& axes) {
  StateSpace out = sys;
  out.A = sys.A(axes, axes);
  out.B = sys.B(axes, Eigen::all);
  out.C = sys.C(Eigen::all, axes);
  out.states.clear();
  for (Index i : axes) out.states.push_back(sys.states[static_cast<size_t>(i)]);
  return out;
}

// A group's reduced model, and when it is a selection of the group's states, their indices.
struct Reduction {
  StateSpace sys;
  Indices axes;
  bool is_selection() const { return static_cast<Index>(axes.size()) == sys.num_states(); }
};

// The reduction of `sys` to span(V), V an orthonormal basis in the coordinates of its balanced
// model bal = F^-1 sys F (F diagonal): (V^T Ab V, V^T Bb, Cb V). When V spans coordinate axes
// only, the same axes of sys itself, which keeps the states' names and units.
Reduction project(const StateSpace& sys, const StateSpace& bal, const MatrixXd& V) {
  const Indices axes = coordinate_axes(V);
  if (static_cast<Index>(axes.size()) == V.cols()) return {select_states(sys, axes), axes};
  StateSpace out = sys;
  out.A = V.transpose() * bal.A * V;
  out.B = V.transpose() * bal.B;
  out.C = bal.C * V;
  out.states.clear();
  assign_default_names(out);
  return {out, {}};
}

// The staircase reduction of one group: controllable, then observable subspace, both in the
// balanced coordinates.
Reduction staircase_minreal(const StateSpace& sys, double tol) {
  const StateSpace bal = detail::balanced(sys);
  const MatrixXd Vc = controllable_basis(bal.A, bal.B, tol);
  const MatrixXd Ac = Vc.transpose() * bal.A * Vc;
  const MatrixXd Vo = controllable_basis(Ac.transpose(), (bal.C * Vc).transpose(), tol);
  if (Vo.cols() == sys.num_states()) {  // minimal as it stands
    Indices all(static_cast<size_t>(sys.num_states()));
    std::iota(all.begin(), all.end(), Index{0});
    return {sys, all};
  }
  return project(sys, bal, Vc * Vo);
}

// The states reached from `seeds` along the nonzero entries of A: forward (x_j -> x_i where
// A(i, j) != 0) or backward.
std::vector<bool> structurally_reached(const MatrixXd& A, std::vector<bool> reached, bool forward) {
  Indices front;
  for (Index i = 0; i < A.rows(); ++i)
    if (reached[static_cast<size_t>(i)]) front.push_back(i);
  while (!front.empty()) {
    const Index j = front.back();
    front.pop_back();
    for (Index i = 0; i < A.rows(); ++i)
      if (!reached[static_cast<size_t>(i)] && (forward ? A(i, j) : A(j, i)) != 0.0) {
        reached[static_cast<size_t>(i)] = true;
        front.push_back(i);
      }
  }
  return reached;
}

// The states that an input reaches and that reach an output through the pattern of (A, B, C).
Indices structurally_minimal_states(const StateSpace& sys) {
  const Index n = sys.num_states();
  std::vector<bool> from_inputs(static_cast<size_t>(n)), to_outputs(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    from_inputs[static_cast<size_t>(i)] = (sys.B.row(i).array() != 0.0).any();
    to_outputs[static_cast<size_t>(i)] = (sys.C.col(i).array() != 0.0).any();
  }
  from_inputs = structurally_reached(sys.A, from_inputs, true);
  to_outputs = structurally_reached(sys.A, to_outputs, false);
  Indices kept;
  for (Index i = 0; i < n; ++i)
    if (from_inputs[static_cast<size_t>(i)] && to_outputs[static_cast<size_t>(i)])
      kept.push_back(i);
  return kept;
}

Index find_root(std::vector<Index>& parent, Index i) {
  while (parent[static_cast<size_t>(i)] != i)
    i = parent[static_cast<size_t>(i)] =
        parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
  return i;
}

// The connected components of A's off-diagonal pattern, each in ascending state order.
std::vector<Indices> uncoupled_blocks(const MatrixXd& A) {
  const Index n = A.rows();
  std::vector<Index> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), Index{0});
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j)
      if (i != j && A(i, j) != 0.0)
        parent[static_cast<size_t>(find_root(parent, i))] = find_root(parent, j);
  std::vector<Indices> blocks;
  for (Index root = 0; root < n; ++root) {
    if (find_root(parent, root) != root) continue;
    blocks.emplace_back();
    for (Index i = 0; i < n; ++i)
      if (find_root(parent, i) == root) blocks.back().push_back(i);
  }
  return blocks;
}

// Whether two spectra have eigenvalues within `radius` of each other (relative to the larger
// modulus).
bool spectra_meet(const Eigen::VectorXcd& a, const Eigen::VectorXcd& b, double radius) {
  for (Index i = 0; i < a.size(); ++i)
    for (Index j = 0; j < b.size(); ++j)
      if (std::abs(a(i) - b(j)) <= radius * std::max(std::abs(a(i)), std::abs(b(j)))) return true;
  return false;
}

// The groups of states that the modal split reduces separately: the uncoupled blocks of A,
// merged where two blocks' spectra meet, each group in ascending state order.
std::vector<Indices> spectral_groups(const StateSpace& sys, double radius) {
  const std::vector<Indices> blocks = uncoupled_blocks(sys.A);
  const Index count = static_cast<Index>(blocks.size());
  std::vector<Eigen::VectorXcd> spectra;
  for (const Indices& block : blocks) spectra.push_back(poles(select_states(sys, block)));
  std::vector<Index> group(blocks.size());
  std::iota(group.begin(), group.end(), Index{0});
  for (Index a = 0; a < count; ++a)
    for (Index b = a + 1; b < count; ++b)
      if (spectra_meet(spectra[static_cast<size_t>(a)], spectra[static_cast<size_t>(b)], radius))
        group[static_cast<size_t>(find_root(group, b))] = find_root(group, a);
  std::vector<Indices> groups;
  for (Index a = 0; a < count; ++a) {
    if (find_root(group, a) != a) continue;
    Indices g;
    for (Index b = 0; b < count; ++b)
      if (find_root(group, b) == a)
        g.insert(g.end(), blocks[static_cast<size_t>(b)].begin(),
                 blocks[static_cast<size_t>(b)].end());
    std::sort(g.begin(), g.end());
    groups.push_back(g);
  }
  return groups;
}

// [A1 0; 0 A2 ...], [B1; B2 ...], [C1 C2 ...] of the reduced groups, with sys's D and names.
StateSpace direct_sum(const StateSpace& sys, const std::vector<StateSpace>& parts) {
  StateSpace out = sys;
  Index n = 0;
  for (const StateSpace& p : parts) n += p.num_states();
  out.A = MatrixXd::Zero(n, n);
  out.B = MatrixXd::Zero(n, sys.B.cols());
  out.C = MatrixXd::Zero(sys.C.rows(), n);
  out.states.clear();
  Index at = 0;
  for (const StateSpace& p : parts) {
    const Index k = p.num_states();
    out.A.block(at, at, k, k) = p.A;
    out.B.middleRows(at, k) = p.B;
    out.C.middleCols(at, k) = p.C;
    at += k;
  }
  assign_default_names(out);
  return out;
}

}  // namespace

StateSpace minreal(const StateSpace& input, double tol) {
  const StateSpace given = detail::checked(input, "minreal");
  if (!(tol > 0.0)) throw InputError("minreal: tol must be positive, got " + std::to_string(tol));
  const Indices kept = structurally_minimal_states(given);
  const StateSpace sys =
      static_cast<Index>(kept.size()) == given.num_states() ? given : select_states(given, kept);
  // Merging blocks is only ever a loss of digits (the single staircase), never a wrong order:
  // the radius is wide enough for the eigenvalues of a defective block (eps^(1/3)).
  const std::vector<Indices> groups = spectral_groups(sys, std::max(1e-4, 10.0 * tol));
  if (groups.size() <= 1) return staircase_minreal(sys, tol).sys;
  std::vector<StateSpace> parts;
  Indices axes;  // the kept states of sys, while every group's reduction is a selection
  bool selections = true;
  for (const Indices& g : groups) {
    Reduction part = staircase_minreal(select_states(sys, g), tol);
    selections = selections && part.is_selection();
    for (Index i : part.axes) axes.push_back(g[static_cast<size_t>(i)]);
    parts.push_back(std::move(part.sys));
  }
  if (!selections) return direct_sum(sys, parts);
  std::sort(axes.begin(), axes.end());
  return select_states(sys, axes);
}

}  // namespace keelson::lti
