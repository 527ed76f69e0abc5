// synthesis/src/thrust_kernel.inc: the exact inverse of the bilinear propeller thrust law, ONE
// source for the library and the generated code. allocation.cpp includes it (thrust_inverse, and
// the per-segment quadratics of a K_T table); export/ embeds this file verbatim (at build time,
// cmake/embed_files.cmake) in every generated force-allocation header, inside the header's
// namespace, as it embeds qp_kernel.inc. A fix here lands in both. It includes nothing and uses
// only <cmath>, which the includer provides; no heap, no exceptions.
//
// The law (modeling/propeller.hpp, propeller_thrust_torque): T = T_nn |n| n + T_nVa |n| V_a, with
// the astern coefficient T_nn_astern for n < 0 where the propeller has one. For a thrust T of sign
// s it is T_nn' m^2 + s T_nVa V_a m = |T| in m = |n|: one positive root since T_nn' > 0.

// Positive roots of a m^2 + b m - t = 0 (t > 0) in ascending order into `roots` (room for 2);
// returns how many. The form without cancellation: q = -(b + sign(b) sqrt(b^2 + 4 a t)) / 2,
// roots q / a and -t / q (Press et al., "Numerical Recipes", 3rd ed., 2007, sec. 5.6).
template <typename Scalar>
int positive_thrust_roots(Scalar a, Scalar b, Scalar t, Scalar* roots) noexcept {
  int count = 0;
  if (a == Scalar(0)) {
    if (b > Scalar(0)) roots[count++] = t / b;
    return count;
  }
  const Scalar disc = b * b + Scalar(4) * a * t;
  if (disc < Scalar(0)) return 0;
  const Scalar q = Scalar(-0.5) * (b + std::copysign(std::sqrt(disc), b));
  const Scalar candidates[2] = {q / a, -t / q};
  for (const Scalar r : candidates)
    if (r > Scalar(0) && std::isfinite(r)) roots[count++] = r;
  if (count == 2 && roots[1] < roots[0]) {
    const Scalar first = roots[1];
    roots[1] = roots[0];
    roots[0] = first;
  }
  return count;
}

// The shaft speed n of thrust `thrust` [N] under the bilinear law (T_nn > 0; T_nn_astern > 0 for
// thrust < 0, or <= 0 for none: T_nn astern too; T_nVa_V_a = T_nVa V_a at the advance speed),
// clamped to [n_min, n_max]; `saturated`: the clamp moved it (the thrust is not reachable there).
template <typename Scalar>
Scalar bilinear_shaft_speed(Scalar T_nn, Scalar T_nn_astern, Scalar T_nVa_V_a, Scalar thrust,
                            Scalar n_min, Scalar n_max, bool& saturated) noexcept {
  Scalar m = Scalar(0);
  if (thrust != Scalar(0)) {
    const Scalar a = thrust < Scalar(0) && T_nn_astern > Scalar(0) ? T_nn_astern : T_nn;
    Scalar roots[2] = {Scalar(0), Scalar(0)};
    positive_thrust_roots(a, std::copysign(Scalar(1), thrust) * T_nVa_V_a, std::abs(thrust), roots);
    m = roots[0];  // a > 0 and |T| > 0: the product of the roots is negative, one is positive
  }
  const Scalar n = std::copysign(m, thrust);
  const Scalar clamped = n < n_min ? n_min : (n > n_max ? n_max : n);
  saturated = clamped != n;
  return clamped;
}
