% Octave's mixsyn on the plant and weights of hinf_process.sh (read from the same JSON files).
pkg load control
P = jsondecode(fileread('hinf_order20_plant.json'));
G = ss(P.A, P.B, P.C, P.D);
s = tf('s');
Ws = (s/2 + 0.3)/(s + 0.3e-3); Wu = tf(0.1); Wt = (s + 5)/(1e-3*s + 10);
[K, N, gam] = mixsyn(G, Ws, Wu, Wt);
printf('gamma %.6f, controller order %d\n', gam, size(K.a, 1));
