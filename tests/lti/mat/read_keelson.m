% Prints what Octave reads from the files keelson wrote (make_keelson_files.sh), %.17g.
1;  % a script, not a function file
function show(name, M)
  printf('%s %dx%d', name, rows(M), columns(M));
  printf(' %.17g', M);   % column-major
  printf('\n');
end
function names(name, c)
  printf('%s', name);
  printf(' %s', c{:});
  printf('\n');
end
for v = {'v73', 'v6'}
  s = load(['keelson_diving_' v{1} '.mat']).sys;
  show([v{1} '.A'], s.A); show([v{1} '.B'], s.B); show([v{1} '.C'], s.C); show([v{1} '.D'], s.D);
  show([v{1} '.Ts'], s.Ts);
  if isfield(s, 'StateName')  % Octave 7.3 reads no cell from a v7.3 file ("unknown datatype")
    names([v{1} '.StateName'], s.StateName); names([v{1} '.InputName'], s.InputName);
    names([v{1} '.OutputName'], s.OutputName);
  end
end
k = load('keelson_K_v7.mat');
show('K', k.K);
