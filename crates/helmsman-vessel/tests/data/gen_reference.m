% Generates the reference derivatives in this folder by evaluating MSS's own model
% files with GNU Octave:
%
%   octave-cli --no-gui gen_reference.m /path/to/MSS/CRAFT/SHIP/models
%
% (MSS revision used: see README.md in this folder.) Each CSV row holds a random state
% x, an input ui, a current (speed Vc in m/s, direction betac in rad, towards, clockwise
% from north) and the derivative xdot. With Vc = 0 xdot is MSS's output unchanged;
% otherwise MSS is evaluated at the water-relative velocity and the current terms are
% added as documented in the crate (nu_dot = nu_r_dot + nu_c_dot, eta_dot = R nu).
args = argv();
addpath(args{1});
rand("state", 20260614);
fmt = @(v) strjoin(arrayfun(@(a) sprintf("%.17g", a), v, "UniformOutput", false), ",");
uni = @(lo, hi) lo + (hi - lo) * rand();
npts = 40;

% ---------------- Mariner ----------------
f = fopen("mariner_reference.csv", "w");
fprintf(f, "u,v,r,x,y,psi,delta,ui,U0,Vc,betac,du,dv,dr,dx,dy,dpsi,ddelta\n");
for k = 1:npts
  x = [uni(-2, 1); uni(-1, 1); uni(-0.02, 0.02); uni(-1e3, 1e3); uni(-1e3, 1e3); ...
       uni(-pi, pi); uni(-0.6, 0.6)];
  ui = uni(-0.9, 0.9);
  if mod(k, 4) == 0, U0 = uni(4, 10); else U0 = 7.7175; end
  if k <= npts / 2, Vc = 0; bc = 0; else Vc = uni(0.1, 2); bc = uni(-pi, pi); end
  if Vc == 0
    xd = mariner(x, ui, U0);
  else
    psi = x(6); uc = Vc * cos(bc - psi); vc = Vc * sin(bc - psi);
    xr = x; xr(1) = x(1) - uc; xr(2) = x(2) - vc;
    xd = mariner(xr, ui, U0);
    xd(1) = xd(1) + vc * x(3); xd(2) = xd(2) - uc * x(3);
    ug = U0 + x(1);  % ground surge speed
    xd(4) = cos(psi) * ug - sin(psi) * x(2);
    xd(5) = sin(psi) * ug + cos(psi) * x(2);
  end
  fprintf(f, "%s\n", fmt([x' ui U0 Vc bc xd']));
end
fclose(f);

% ---------------- Tanker ----------------
f = fopen("tanker_reference.csv", "w");
fprintf(f, "u,v,r,x,y,psi,delta,n,delta_c,n_c,h,Vc,betac,du,dv,dr,dx,dy,dpsi,ddelta,dn\n");
for k = 1:npts
  x = [uni(2, 10); uni(-1, 1); uni(-0.01, 0.01); uni(-1e3, 1e3); uni(-1e3, 1e3); ...
       uni(-pi, pi); uni(-0.2, 0.2); uni(20, 90)];
  if mod(k, 3) == 0, h = uni(18.6, 41); else h = uni(41, 300); end
  ui = [uni(-0.3, 0.3); uni(-100, 100); h];
  if k <= npts / 2, Vc = 0; bc = 0; else Vc = uni(0.1, 1.5); bc = uni(-pi, pi); end
  if Vc == 0
    xd = tanker(x, ui);
  else
    psi = x(6); uc = Vc * cos(bc - psi); vc = Vc * sin(bc - psi);
    xr = x; xr(1) = x(1) - uc; xr(2) = x(2) - vc;
    xd = tanker(xr, ui);
    xd(1) = xd(1) + vc * x(3); xd(2) = xd(2) - uc * x(3);
    xd(4) = cos(psi) * x(1) - sin(psi) * x(2);
    xd(5) = sin(psi) * x(1) + cos(psi) * x(2);
  end
  fprintf(f, "%s\n", fmt([x' ui' Vc bc xd']));
end
fclose(f);

% ---------------- Container ----------------
f = fopen("container_reference.csv", "w");
fprintf(f, "u,v,r,x,y,psi,p,phi,delta,n,delta_c,n_c,Vc,betac,du,dv,dr,dx,dy,dpsi,dp,dphi,ddelta,dn\n");
for k = 1:npts
  x = [uni(3, 9); uni(-1, 1); uni(-0.02, 0.02); uni(-1e3, 1e3); uni(-1e3, 1e3); ...
       uni(-pi, pi); uni(-0.02, 0.02); uni(-0.2, 0.2); uni(-0.3, 0.3); uni(10, 170)];
  ui = [uni(-0.3, 0.3); uni(-200, 200)];
  if k <= npts / 2, Vc = 0; bc = 0; else Vc = uni(0.1, 1.5); bc = uni(-pi, pi); end
  if Vc == 0
    xd = container(x, ui);
  else
    psi = x(6); phi = x(8); p = x(7);
    uc = Vc * cos(bc - psi); vc = Vc * sin(bc - psi) / cos(phi);
    xr = x; xr(1) = x(1) - uc; xr(2) = x(2) - vc;
    xd = container(xr, ui);
    psidot = cos(phi) * x(3);
    xd(1) = xd(1) + Vc * sin(bc - psi) * psidot;
    xd(2) = xd(2) - Vc * cos(bc - psi) * psidot / cos(phi) ...
            + Vc * sin(bc - psi) * sin(phi) * p / cos(phi)^2;
    xd(4) = cos(psi) * x(1) - sin(psi) * cos(phi) * x(2);
    xd(5) = sin(psi) * x(1) + cos(psi) * cos(phi) * x(2);
  end
  fprintf(f, "%s\n", fmt([x' ui' Vc bc xd']));
end
fclose(f);
