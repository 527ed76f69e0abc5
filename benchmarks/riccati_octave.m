% The Octave anchor of synthesis_bench's BM_Care / BM_Dare / BM_CareIllPosedRefusal: Octave's
% care and dare (control package, SLICOT SB02OD) on the same matrices, bit for bit (the generator
% of tests/support/riccati_problems.hpp), timed by CPU time, median of repeated solves, with
% the relative residual in keelson's normalisation (RiccatiSolution::relative_residual).
% For measuring only (Octave is no dependency of keelson):
%   OPENBLAS_NUM_THREADS=1 octave-cli --no-gui benchmarks/riccati_octave.m
1;
pkg load control

function M = pseudo_random(r, c, offset)
  k = offset + (0:r * c - 1)';
  x = 43758.5453 * sin(k + 1);
  M = reshape(sqrt(3) * (2 * (x - floor(x)) - 1), r, c);
end

function [A, B, Q, R] = riccati_problem(n, a_scale, m)
  if m == 0
    m = max(1, floor(n / 4));
  end
  A = a_scale * pseudo_random(n, n, 0) / sqrt(n);
  B = pseudo_random(n, m, n * n);
  Q = eye(n);
  R = eye(m);
end

function res = care_residual(A, B, Q, R, X)
  K = R \ (B' * X);
  AtX = A' * X;
  quad = X * B * K;
  res = norm(AtX + AtX' - quad + Q, 'fro') / ...
        (norm(Q, 'fro') + 2 * norm(AtX, 'fro') + norm(quad, 'fro'));
end

function res = dare_residual(A, B, Q, R, X)
  AtXB = A' * X * B;
  K = (R + B' * X * B) \ AtXB';
  AtXA = A' * X * A;
  quad = AtXB * K;
  res = norm(AtXA - X - quad + Q, 'fro') / ...
        (norm(Q, 'fro') + norm(AtXA, 'fro') + norm(X, 'fro') + norm(quad, 'fro'));
end

function t = median_cpu(f, reps)
  times = zeros(reps, 1);
  for i = 1:reps
    t0 = cputime();
    f();
    times(i) = cputime() - t0;
  end
  t = median(times);
end

sizes = [12, 50, 100, 200];
reps = [400, 40, 15, 5];
for i = 1:numel(sizes)
  n = sizes(i);
  [A, B, Q, R] = riccati_problem(n, 1.0, 0);
  X = care(A, B, Q, R);
  t = median_cpu(@() care(A, B, Q, R), reps(i));
  printf('care n = %3d: %9.3f ms CPU, relative residual %.2e\n', n, 1e3 * t, ...
         care_residual(A, B, Q, R, X));
  [A, B, Q, R] = riccati_problem(n, 0.9, 0);
  X = dare(A, B, Q, R);
  t = median_cpu(@() dare(A, B, Q, R), reps(i));
  printf('dare n = %3d: %9.3f ms CPU, relative residual %.2e\n', n, 1e3 * t, ...
         dare_residual(A, B, Q, R, X));
end
% The ill-posed case: n = 100 driven by m = 3 inputs.
[A, B, Q, R] = riccati_problem(100, 1.0, 3);
[X, L] = care(A, B, Q, R);
t = median_cpu(@() care(A, B, Q, R), 5);
printf('care ill-posed n = 100, m = 3: %9.3f ms CPU, relative residual %.2e, max Re(eig(A - B K)) %.3g\n', ...
       1e3 * t, care_residual(A, B, Q, R, X), max(real(L)));
