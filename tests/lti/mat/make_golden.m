% Golden .mat files for tests/lti/mat_test.cpp, written by Octave 7.3 (+ control 3.x):
%   cd tests/lti/mat && octave --no-gui --quiet make_golden.m > golden_octave.txt
% Files: golden_ss_v7.mat and golden_ss_v6.mat (a struct sys in the layout of MATLAB's ss, as a
% MATLAB user saves ssdata and the signal names), golden_abcd_v7.mat (the bare variables of
% `save P.mat A B C D Ts`), golden_tf_v7.mat (num, den cells of tfdata, a discrete 2x1 model).
% The printed values (%.17g, exact for a double) are the oracle of the test.
pkg load control
G = ss([-0.5 1/3; -2 -0.3], [0; 1.25], [1 0; 0 1], [0; 0.1], ...
       'StateName', {'w'; 'theta'}, 'InputName', {'delta_s'}, 'OutputName', {'w'; 'theta'});
[A, B, C, D] = ssdata(G);
Ts = G.Ts;
sys = struct('A', A, 'B', B, 'C', C, 'D', D, 'Ts', Ts, 'StateName', {G.StateName}, ...
             'InputName', {G.InputName}, 'OutputName', {G.OutputName});
save -v7 golden_ss_v7.mat sys
save -v6 golden_ss_v6.mat sys
save -v7 golden_abcd_v7.mat A B C D Ts
H = tf({[0.5 0.1]; [1]}, {[1 -0.9]; [1 -1.2 0.36]}, 0.1);
[num, den] = tfdata(H);
Ts = H.Ts;
save -v7 golden_tf_v7.mat num den Ts
function show(name, M)
  printf('%s %dx%d', name, rows(M), columns(M));
  printf(' %.17g', M);   % column-major
  printf('\n');
end
show('A', A); show('B', B); show('C', C); show('D', D); show('Ts', G.Ts);
states = G.StateName; inputs = G.InputName; outputs = G.OutputName;  % a property's {:} gives one
printf('StateName %s %s\n', states{:});
printf('InputName %s\n', inputs{:});
printf('OutputName %s %s\n', outputs{:});
show('num{1}', num{1}); show('num{2}', num{2}); show('den{1}', den{1}); show('den{2}', den{2});
show('tf.Ts', Ts);
% What keelson must refuse, by name (golden_hostile_v7.mat): complex, sparse, 3-D, a struct array,
% a char matrix, NaN, a function handle; and what it converts: int32, logical, single. The
% function handle is last: matio stops listing a file's variables at one (docs/matlab.md).
z = [1+2i, 3]; S = sparse(eye(2)); T = ones(2, 2, 2); sa = struct('a', {1, 2});
cm = ['ab'; 'cd']; nanv = [1 NaN]; fh = @sin; i32 = int32([1 -2 3]); lg = logical([1 0]);
sg = single(0.5);
save -v7 golden_hostile_v7.mat z S T sa cm nanv i32 lg sg fh
