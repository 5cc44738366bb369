% Rudder-step trajectories integrated with forward Euler (as MSS's euler2) in GNU Octave
% using MSS's own model files:
%
%   octave-cli --no-gui gen_trajectory.m /path/to/MSS/CRAFT/SHIP/models
%
% From the cruise state (the tanker and container cruise speeds are the crate's surge
% equilibria at 80 rpm, printed to 17 digits), a 10 deg rudder command from t = 0,
% dt = 0.1 s, 300 s; one row per second: t, x.
args = argv();
addpath(args{1});
fmt = @(v) strjoin(arrayfun(@(a) sprintf("%.17g", a), v, "UniformOutput", false), ",");
h = 0.1; N = 3000; d = 10 * pi / 180;
ships = {"mariner", "tanker", "container"};
x0s = {zeros(7, 1), [8.180004036779643; 0; 0; 0; 0; 0; 0; 80], ...
       [8.376672395255794; 0; 0; 0; 0; 0; 0; 0; 0; 80]};
uis = {d, [d; 80; 200], [d; 80]};
names = {"u,v,r,x,y,psi,delta", "u,v,r,x,y,psi,delta,n", "u,v,r,x,y,psi,p,phi,delta,n"};
for s = 1:3
  f = fopen([ships{s} "_euler_step10.csv"], "w");
  fprintf(f, "t,%s\n", names{s});
  x = x0s{s};
  for i = 0:N
    if mod(i, 10) == 0, fprintf(f, "%s\n", fmt([i * h x'])); end
    xd = feval(ships{s}, x, uis{s});
    x = x + h * xd;
  end
  fclose(f);
end
