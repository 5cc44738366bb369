% Per-step reference outputs of MSS's ILOS and ALOS guidance laws on the thesis's
% Table 2 waypoint path, for crates/helmsman-los/tests (mss_reference.rs).
%
% Runs MSS's own GNC/ILOSpsi.m and GNC/ALOSpsi.m (github.com/cybergalactic/MSS) in GNU
% Octave on a synthetic position sequence and writes mss_reference.csv beside this file.
%
%   octave --no-gui --quiet mss_reference.m /path/to/MSS [MSS revision]
%
% The positions run along the path at arc-length samples, with a lateral offset
% A_k sin(pi s / d_k) on leg k (zero at both corners) and a constant 40 m offset past
% the last waypoint, where MSS continues along the last bearing. On each leg one
% sample lies 0.5 m before the corner: there MSS's rule (along-track distance left
% < R_switch = 1 m) switches after computing that step's output, and the next sample
% lies past the corner's normal line, where a tracker switching on x_e >= d also uses
% the next leg. Both rules therefore use the same leg at every sample (the Rust test
% checks this through y_e).

args = argv();
if numel(args) < 1
  error('usage: octave mss_reference.m MSS_DIR');
end
addpath(fullfile(args{1}, 'GNC'));
revision = 'unknown revision';
if numel(args) >= 2
  revision = args{2};
end
here = fileparts(mfilename('fullpath'));

wpt.pos.x = [0; -3880; -2248; -3878; -2246];
wpt.pos.y = [600; -4680; -7662; -10644; -13626];
amp = [80; -50; 60; -40];   % lateral offset amplitude per leg, m
per_leg = 24;               % regular samples per leg
h = 0.5;                    % sampling time, s
Delta_h = 500;              % look-ahead distance, m
kappa = 0.2;                % ILOS integral gain (dimensionless)
gamma_h = 1e-4;             % ALOS adaptation gain, 1/(m s)
R_switch = 1;               % switching distance, m

pos = zeros(0, 2);
for k = 1:4
  p0 = [wpt.pos.x(k), wpt.pos.y(k)];
  p1 = [wpt.pos.x(k+1), wpt.pos.y(k+1)];
  d = norm(p1 - p0);
  t = (p1 - p0) / d;
  n = [-t(2), t(1)];        % starboard normal in (north, east)
  s = [d * (1:per_leg - 1) / per_leg, d - 0.5];
  if k == 1
    s = [0, s];
  end
  for j = 1:numel(s)
    pos(end+1, :) = p0 + s(j) * t + amp(k) * sin(pi * s(j) / d) * n;
  end
end
% Past the last waypoint, along the last bearing, 40 m to starboard.
for j = 1:12
  pos(end+1, :) = p1 + (25 * j) * t + 40 * n;
end

clear ILOSpsi ALOSpsi
rows = size(pos, 1);
out = zeros(rows, 8);
for i = 1:rows
  [psi_i, ye_i] = ILOSpsi(pos(i,1), pos(i,2), Delta_h, kappa, h, R_switch, wpt);
  [psi_a, ye_a, beta_hat, k_act] = ALOSpsi(pos(i,1), pos(i,2), Delta_h, gamma_h, h, R_switch, wpt);
  out(i, :) = [pos(i,1), pos(i,2), psi_i, ye_i, psi_a, ye_a, beta_hat, k_act];
end

f = fopen(fullfile(here, 'mss_reference.csv'), 'w');
fprintf(f, '# MSS GNC/ILOSpsi.m and GNC/ALOSpsi.m (%s) run by mss_reference.m (GNU Octave %s)\n', revision, version());
fprintf(f, '# h = %g s, Delta_h = %g m, kappa = %g, gamma_h = %g, R_switch = %g m\n', h, Delta_h, kappa, gamma_h, R_switch);
fprintf(f, 'north,east,ilos_psi_ref,ilos_y_e,alos_psi_ref,alos_y_e,alos_beta_hat,alos_k_active\n');
for i = 1:rows
  fprintf(f, '%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n', out(i, 1:7), out(i, 8));
end
fclose(f);
