"""Numerical reconstruction checks + test vectors for the Visnyk NAU 2006 No.4 paper.
Conventions (see theory.md):
  geographic frame n: x = North, y = East, z = Up (ellipsoid normal), specific force f = a_inertial - G
  (numerically identical, for the vertical channel, to the paper's literal f = G - a on a Down axis).
  D_vec = C_u^n [ a_inertial - Omega x (Omega x r) ] = a_rel + 2 Omega x v_rel   (n-frame components)
  f_x = g*zeta + D1, f_y = g*eta + D2, f_z = g + D
"""
import os
import json, math
import mpmath as mp
import numpy as np
mp.mp.dps = 50

A = mp.mpf(6378137.0)
FL = 1/mp.mpf('298.257223563')
E2 = FL*(2-FL)
OM = mp.mpf('7.292115e-5')
GE, KS = mp.mpf('9.7803253359'), mp.mpf('0.00193185265241')   # WGS-84 Somigliana

def f12(x):  # float (15 significant digits); |x| < 1e-40 (round-off of exact zeros) -> 0.0
    x = mp.mpf(x)
    return 0.0 if abs(x) < mp.mpf('1e-40') else float(mp.nstr(x, 15))

def MN(phi):
    w = mp.sqrt(1 - E2*mp.sin(phi)**2)
    return A*(1-E2)/w**3, A/w
def dMN(phi):
    s, c = mp.sin(phi), mp.cos(phi); w2 = 1 - E2*s**2
    return 3*A*(1-E2)*E2*s*c/w2**mp.mpf(2.5), A*E2*s*c/w2**mp.mpf(1.5)
def somigliana(phi):
    s2 = mp.sin(phi)**2
    return GE*(1+KS*s2)/mp.sqrt(1-E2*s2)

# ---------------- trajectory built from navigation parameters -----------------
def traj_coeffs(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    Vd, kd, hd, hdd = p['Vdot'], p['kdot'], p['hdot'], p['hddot']
    M, N = MN(phi); Mp, Np = dMN(phi)
    VN, VE = V*mp.cos(k), V*mp.sin(k)
    VNd = Vd*mp.cos(k) - V*kd*mp.sin(k)
    VEd = Vd*mp.sin(k) + V*kd*mp.cos(k)
    phid = VN/(M+h)
    lamd = VE/((N+h)*mp.cos(phi))
    phidd = (VNd - (Mp*phid + hd)*phid)/(M+h)
    lamdd = (VEd - ((Np*phid + hd)*mp.cos(phi) - (N+h)*mp.sin(phi)*phid)*lamd)/((N+h)*mp.cos(phi))
    return dict(phid=phid, lamd=lamd, phidd=phidd, lamdd=lamdd, VN=VN, VE=VE, VNd=VNd, VEd=VEd, M=M, N=N)

def geodetic_state(p, c, t):
    phi = p['lat'] + c['phid']*t + c['phidd']*t**2/2
    lam = p['lon'] + c['lamd']*t + c['lamdd']*t**2/2
    h = p['h'] + p['hdot']*t + p['hddot']*t**2/2
    return phi, lam, h

def r_inertial(p, c, t):
    phi, lam, h = geodetic_state(p, c, t)
    N = A/mp.sqrt(1-E2*mp.sin(phi)**2)
    lu = lam + OM*t
    return [(N+h)*mp.cos(phi)*mp.cos(lu), (N+h)*mp.cos(phi)*mp.sin(lu), (N*(1-E2)+h)*mp.sin(phi)]

def Cun(phi, lu):  # rows: North, East, Up of the geodetic frame, in inertial coordinates
    return [[-mp.sin(phi)*mp.cos(lu), -mp.sin(phi)*mp.sin(lu), mp.cos(phi)],
            [-mp.sin(lu), mp.cos(lu), 0],
            [mp.cos(phi)*mp.cos(lu), mp.cos(phi)*mp.sin(lu), mp.sin(phi)]]

# ---- method (b): numerical double differentiation of r_u(t) in the inertial frame
def D_numeric(p):
    c = traj_coeffs(p)
    acc = [mp.diff(lambda tt, i=i: r_inertial(p, c, tt)[i], 0, 2) for i in range(3)]
    r0 = r_inertial(p, c, 0)
    ai = [acc[0] + OM**2*r0[0], acc[1] + OM**2*r0[1], acc[2]]   # a - Omega x (Omega x r)
    C = Cun(p['lat'], p['lon'])
    Dv = [sum(C[i][j]*ai[j] for j in range(3)) for i in range(3)]
    return dict(D1=Dv[0], D2=Dv[1], D=Dv[2])

# ---- method (a1): exact closed form in navigation parameters (ellipsoidal; = NED mechanisation)
def D_nav_exact(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    c = traj_coeffs(p); M, N = c['M'], c['N']; VN, VE = c['VN'], c['VE']; hd, hdd = p['hdot'], p['hddot']
    D = hdd - VN**2/(M+h) - VE**2/(N+h) - 2*OM*VE*mp.cos(phi)
    D1 = c['VNd'] + VN*hd/(M+h) + VE**2*mp.tan(phi)/(N+h) + 2*OM*VE*mp.sin(phi)
    D2 = c['VEd'] + VE*hd/(N+h) - VN*VE*mp.tan(phi)/(N+h) - 2*OM*VN*mp.sin(phi) + 2*OM*hd*mp.cos(phi)
    return dict(D1=D1, D2=D2, D=D)

# ---- method (a2): the paper's geocentric expressions (conclusions), fed with the exact geocentric
#      spherical coordinates r, phi_c, lambda of the point and xi = phi - phi_c
def D_paper_geocentric(p):
    c = traj_coeffs(p)
    def sph(tt):
        phi, lam, h = geodetic_state(p, c, tt)
        N = A/mp.sqrt(1-E2*mp.sin(phi)**2)
        X, Z = (N+h)*mp.cos(phi), (N*(1-E2)+h)*mp.sin(phi)
        r = mp.sqrt(X**2+Z**2)
        return r, mp.asin(Z/r), lam
    r, pc, lam = sph(0)
    rd, pcd, lamd = [mp.diff(lambda tt, i=i: sph(tt)[i], 0, 1) for i in range(3)]
    rdd, pcdd, lamdd = [mp.diff(lambda tt, i=i: sph(tt)[i], 0, 2) for i in range(3)]
    phi = p['lat']; xi = phi - pc
    D1 = (r*pcdd + 2*rd*pcd)*mp.cos(xi) - (rdd - r*pcd**2)*mp.sin(xi) + r*lamd**2*mp.cos(pc)*mp.sin(phi) + 2*OM*r*lamd*mp.cos(pc)*mp.sin(phi)
    D2 = r*lamdd*mp.cos(pc) + 2*rd*lamd*mp.cos(pc) - 2*r*pcd*lamd*mp.sin(pc) + 2*OM*rd*mp.cos(pc) - 2*OM*r*pcd*mp.sin(pc)
    D = (r*pcdd + 2*rd*pcd)*mp.sin(xi) + (rdd - r*pcd**2)*mp.cos(xi) - r*lamd**2*mp.cos(pc)*mp.cos(phi) - 2*OM*r*lamd*mp.cos(pc)*mp.cos(phi)
    return dict(D1=D1, D2=D2, D=D, geo=dict(r=r, phic=pc, xi=xi, rdot=rd, rddot=rdd, phicdot=pcd, phicddot=pcdd, lamdot=lamd, lamddot=lamdd))

# ---- method (a3): paper-level simplified (spherical radius r = r0 + h, r0 = a(1 - e sin^2 phi), e = flattening)
def D_paper_level(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    Vd, kd, hd, hdd = p['Vdot'], p['kdot'], p['hdot'], p['hddot']
    r = A*(1 - FL*mp.sin(phi)**2) + h
    VN, VE = V*mp.cos(k), V*mp.sin(k)
    D = hdd - V**2/r - 2*OM*V*mp.sin(k)*mp.cos(phi)
    D1 = Vd*mp.cos(k) - V*kd*mp.sin(k) + VN*hd/r + VE**2*mp.tan(phi)/r + 2*OM*VE*mp.sin(phi)
    D2 = Vd*mp.sin(k) + V*kd*mp.cos(k) + VE*hd/r - VN*VE*mp.tan(phi)/r - 2*OM*VN*mp.sin(phi) + 2*OM*hd*mp.cos(phi)
    return dict(D1=D1, D2=D2, D=D)

# ---- Harlan (1968) eq. 17 (first order in flattening, velocity at flight height): D = hddot - E
def harlan17(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    VN, VE = V*mp.cos(k), V*mp.sin(k); s2 = mp.sin(phi)**2
    E = VN**2/A*(1 - h/A + FL*(2-3*s2)) + VE**2/A*(1 - h/A - FL*s2) + 2*OM*VE*mp.cos(phi)
    return E

deg = mp.pi/180
cases = [
 dict(name='stationary', lat=45*deg, lon=30*deg, h=mp.mpf(0), V=mp.mpf(0), k=mp.mpf(0), Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(0), hddot=mp.mpf(0)),
 dict(name='stationary_h5000', lat=60*deg, lon=-75*deg, h=mp.mpf(5000), V=mp.mpf(0), k=mp.mpf(0), Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(0), hddot=mp.mpf(0)),
 dict(name='east_level_45deg_78mps', lat=45*deg, lon=30*deg, h=mp.mpf(0), V=mp.mpf(78), k=90*deg, Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(0), hddot=mp.mpf(0)),
 dict(name='east_level_45deg_200mps_h3000', lat=45*deg, lon=30*deg, h=mp.mpf(3000), V=mp.mpf(200), k=90*deg, Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(0), hddot=mp.mpf(0)),
 dict(name='north_climbing', lat=50*deg, lon=10*deg, h=mp.mpf(2000), V=mp.mpf(150), k=mp.mpf(0), Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(5), hddot=mp.mpf('0.2')),
 dict(name='general_manoeuvre_south', lat=-33.9*deg, lon=151.2*deg, h=mp.mpf(8000), V=mp.mpf(230), k=235*deg, Vdot=mp.mpf('0.8'), kdot=mp.mpf('0.01'), hdot=mp.mpf(-7), hddot=mp.mpf('-0.3')),
 dict(name='high_lat_NE_78mps', lat=80*deg, lon=0*deg, h=mp.mpf(1000), V=mp.mpf(78), k=45*deg, Vdot=mp.mpf(0), kdot=mp.mpf(0), hdot=mp.mpf(0), hddot=mp.mpf(0)),
]

out = dict(meta=dict(
  source='Visnyk NAU 2006 No.4, "Alignment of accelerometer measuring axes when placed on a moving base" - reconstruction',
  units='SI: m, s, rad, m/s, m/s^2; 1 mGal = 1e-5 m/s^2',
  frame='geographic n: x=North, y=East, z=Up along ellipsoid normal; specific force f = a_inertial - G (conventional). '
        'Vertical channel identical to paper literal f = G - a resolved on a Down axis; D1, D2 change sign in that convention.',
  D_definition='D_vec = C_u^n [ d2r_u/dt2 - Omega x (Omega x r_u) ] = a_rel + 2 Omega x v_rel ; f = (g*zeta + D1, g*eta + D2, g + D)',
  heading='k measured clockwise from North (0=N, pi/2=E); V = horizontal ground speed; V_N = V cos k, V_E = V sin k',
  ellipsoid='WGS-84 a=6378137, 1/f=298.257223563; Omega3 = 7.292115e-5 rad/s',
  trajectory_for_numeric_check='phi(t)=lat+phidot t+phiddot t^2/2, lambda(t)=lon+lamdot t+lamddot t^2/2, h(t)=h+hdot t+hddot t^2/2, '
        'with phidot=V_N/(M+h), lamdot=V_E/((N+h)cos phi) and phiddot, lamddot chosen so that d(V_N)/dt, d(V_E)/dt match Vdot,kdot; '
        'r_u(t) = [(N+h)cos phi cos(lambda+Omega t), (N+h)cos phi sin(lambda+Omega t), (N(1-e^2)+h) sin phi]; t0 = 0'),
  constants=dict(a=float(A), flattening=f12(FL), e2=f12(E2), Omega3=float(OM)))

Dcases = []
for p in cases:
    num = D_numeric(p); ex = D_nav_exact(p); geo = D_paper_geocentric(p); pl = D_paper_level(p)
    c = traj_coeffs(p)
    E17 = harlan17(p)
    rec = dict(name=p['name'],
        inputs=dict(lat_rad=f12(p['lat']), lon_rad=f12(p['lon']), h_m=f12(p['h']), V_mps=f12(p['V']), k_rad=f12(p['k']),
                    Vdot_mps2=f12(p['Vdot']), kdot_radps=f12(p['kdot']), hdot_mps=f12(p['hdot']), hddot_mps2=f12(p['hddot'])),
        derived=dict(phidot=f12(c['phid']), lamdot=f12(c['lamd']), phiddot=f12(c['phidd']), lamddot=f12(c['lamdd']),
                     M_m=f12(c['M']), N_m=f12(c['N']),
                     geocentric=dict((kk, f12(vv)) for kk, vv in geo['geo'].items())),
        expected=dict(D_mps2=f12(ex['D']), D1_mps2=f12(ex['D1']), D2_mps2=f12(ex['D2']),
                      D_mGal=f12(ex['D']*1e5), D1_mGal=f12(ex['D1']*1e5), D2_mGal=f12(ex['D2']*1e5)),
        method_closed_form_nav_exact=dict(D=f12(ex['D']), D1=f12(ex['D1']), D2=f12(ex['D2'])),
        method_numeric_inertial_2nd_derivative=dict(D=f12(num['D']), D1=f12(num['D1']), D2=f12(num['D2'])),
        method_paper_geocentric_formulas_exact_coords=dict(D=f12(geo['D']), D1=f12(geo['D1']), D2=f12(geo['D2'])),
        method_paper_level_spherical_r0_plus_h=dict(D=f12(pl['D']), D1=f12(pl['D1']), D2=f12(pl['D2'])),
        harlan1968_eq17_D=f12(p['hddot'] - E17),
        max_abs_diff_numeric_vs_closed_mps2=f12(max(abs(num[k_]-ex[k_]) for k_ in ('D','D1','D2'))),
        max_abs_diff_geocentric_vs_closed_mps2=f12(max(abs(geo[k_]-ex[k_]) for k_ in ('D','D1','D2'))),
        paper_level_minus_exact_mGal=dict((k_, f12((pl[k_]-ex[k_])*1e5)) for k_ in ('D','D1','D2')),
        harlan17_minus_exact_D_mGal=f12((p['hddot'] - E17 - ex['D'])*1e5),
    )
    Dcases.append(rec)
    print(p['name'], 'D=%.12e D1=%.12e D2=%.12e' % (ex['D'], ex['D1'], ex['D2']))
    print('   numeric diff %.3e  geocentric diff %.3e  paper-level-exact (mGal) D %.4f D1 %.4f D2 %.4f  harlan17-exact %.4f mGal' % (
        rec['max_abs_diff_numeric_vs_closed_mps2'], rec['max_abs_diff_geocentric_vs_closed_mps2'],
        rec['paper_level_minus_exact_mGal']['D'], rec['paper_level_minus_exact_mGal']['D1'], rec['paper_level_minus_exact_mGal']['D2'],
        rec['harlan17_minus_exact_D_mGal']))
out['D_terms'] = Dcases

# ---------------- height (free-air) terms, eqs (8),(9), and g0 = G0 - Omega^2 r0 cos(phic) cos(phi)
H = []
for (latd, h) in [(45, 0), (45, 1000), (60, 5000), (0, 10000)]:
    phi = latd*deg
    pc = mp.atan((1-E2)*mp.tan(phi))
    r0 = A*mp.sqrt((1 - E2*(2-E2)*mp.sin(phi)**2)/(1-E2*mp.sin(phi)**2))  # exact geocentric radius of the ellipsoid point
    r0_paper = A*(1 - FL*mp.sin(phi)**2)
    g0 = somigliana(phi)
    G0 = g0 + OM**2*r0*mp.cos(pc)*mp.cos(phi)
    Gz_exact = G0*(1+h/r0)**-2
    Gz_lin = G0*(1-2*h/r0)
    Dh_exact = Gz_exact - G0 - OM**2*h*mp.cos(pc)*mp.cos(phi)
    Dh_lin = -2*G0*h/r0 - OM**2*h*mp.cos(pc)*mp.cos(phi)
    H.append(dict(lat_rad=f12(phi), h_m=f12(h), g0_somigliana_mps2=f12(g0), r0_exact_m=f12(r0), r0_paper_a_1_minus_e_sin2_m=f12(r0_paper),
                  phic_rad=f12(pc), xi_exact_rad=f12(phi-pc), xi_paper_e_sin2phi_rad=f12(FL*mp.sin(2*phi)),
                  G0_mps2=f12(G0), Gz_eq8_mps2=f12(Gz_exact), Gz_eq9_mps2=f12(Gz_lin),
                  height_term_exact_mps2=f12(Dh_exact), height_term_linear_mps2=f12(Dh_lin),
                  fz_stationary_exact_mps2=f12(g0 + Dh_exact)))
out['height_terms'] = H
print('height terms', H[1])

# ---------------- sensitivities of D (exact ellipsoidal D + optional linear height term)
def sens(p, with_height=True):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    M, N = MN(phi); Mp, Np = dMN(phi)
    dV = -2*V*(mp.cos(k)**2/(M+h) + mp.sin(k)**2/(N+h)) - 2*OM*mp.sin(k)*mp.cos(phi)
    dk = -V**2*mp.sin(2*k)*(1/(N+h) - 1/(M+h)) - 2*OM*V*mp.cos(k)*mp.cos(phi)
    dphi = V**2*mp.cos(k)**2*Mp/(M+h)**2 + V**2*mp.sin(k)**2*Np/(N+h)**2 + 2*OM*V*mp.sin(k)*mp.sin(phi)
    dh = V**2*mp.cos(k)**2/(M+h)**2 + V**2*mp.sin(k)**2/(N+h)**2
    if with_height:
        pc = mp.atan((1-E2)*mp.tan(phi))
        r0 = A*mp.sqrt((1 - E2*(2-E2)*mp.sin(phi)**2)/(1-E2*mp.sin(phi)**2))
        G0 = somigliana(phi) + OM**2*r0*mp.cos(pc)*mp.cos(phi)
        dh += -2*G0/r0 - OM**2*mp.cos(pc)*mp.cos(phi)
    return dict(V=dV, k=dk, phi=dphi, h=dh, hdot=mp.mpf(0), hddot=mp.mpf(1))

def Dfun(p, with_height=True):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    M, N = MN(phi)
    D = p['hddot'] - V**2*mp.cos(k)**2/(M+h) - V**2*mp.sin(k)**2/(N+h) - 2*OM*V*mp.sin(k)*mp.cos(phi)
    if with_height:
        pc = mp.atan((1-E2)*mp.tan(phi))
        r0 = A*mp.sqrt((1 - E2*(2-E2)*mp.sin(phi)**2)/(1-E2*mp.sin(phi)**2))
        G0 = somigliana(phi) + OM**2*r0*mp.cos(pc)*mp.cos(phi)
        D += -2*G0*h/r0 - OM**2*h*mp.cos(pc)*mp.cos(phi)
    return D

S = []
dD = mp.mpf('1e-5')
def geoc(phi):
    pc = mp.atan((1-E2)*mp.tan(phi))
    r0 = A*mp.sqrt((1 - E2*(2-E2)*mp.sin(phi)**2)/(1-E2*mp.sin(phi)**2))
    return pc, r0
def Dheight(phi, h):
    pc, r0 = geoc(phi)
    G0 = somigliana(phi) + OM**2*r0*mp.cos(pc)*mp.cos(phi)
    return -2*G0*h/r0 - OM**2*h*mp.cos(pc)*mp.cos(phi)
def sens_motion(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    M, N = MN(phi); Mp, Np = dMN(phi)
    return dict(V=-2*V*(mp.cos(k)**2/(M+h) + mp.sin(k)**2/(N+h)) - 2*OM*mp.sin(k)*mp.cos(phi),
                k=-V**2*mp.sin(2*k)*(1/(N+h) - 1/(M+h)) - 2*OM*V*mp.cos(k)*mp.cos(phi),
                phi=V**2*mp.cos(k)**2*Mp/(M+h)**2 + V**2*mp.sin(k)**2*Np/(N+h)**2 + 2*OM*V*mp.sin(k)*mp.sin(phi),
                h=V**2*mp.cos(k)**2/(M+h)**2 + V**2*mp.sin(k)**2/(N+h)**2,
                hdot=mp.mpf(0), hddot=mp.mpf(1))
def sens_paper_level(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    r = A*(1 - FL*mp.sin(phi)**2) + h
    return dict(V=-2*V/r - 2*OM*mp.sin(k)*mp.cos(phi), k=-2*OM*V*mp.cos(k)*mp.cos(phi),
                phi=2*OM*V*mp.sin(k)*mp.sin(phi) - V**2*A*FL*mp.sin(2*phi)/r**2, h=V**2/r**2, hdot=mp.mpf(0), hddot=mp.mpf(1))
def Dmotion(p):
    phi, h, V, k = p['lat'], p['h'], p['V'], p['k']
    M, N = MN(phi)
    return p['hddot'] - V**2*mp.cos(k)**2/(M+h) - V**2*mp.sin(k)**2/(N+h) - 2*OM*V*mp.sin(k)*mp.cos(phi)
def Dtot(p):
    return Dmotion(p) + Dheight(p['lat'], p['h'])
for p in [cases[2], cases[4], dict(cases[2], name='north_level_45deg_78mps', k=mp.mpf(0)), cases[5]]:
    s = sens_motion(p)
    pc, r0 = geoc(p['lat'])
    G0 = somigliana(p['lat']) + OM**2*r0*mp.cos(pc)*mp.cos(p['lat'])
    sh = dict(h=-2*G0/r0 - OM**2*mp.cos(pc)*mp.cos(p['lat']), phi=mp.diff(lambda x: Dheight(x, p['h']), p['lat']))
    st = dict(s); st['h'] = s['h'] + sh['h']; st['phi'] = s['phi'] + sh['phi']
    fd = {}
    for key, step in [('V', 1e-3), ('k', 1e-6), ('lat', 1e-7), ('h', 1e-2), ('hddot', 1e-3)]:
        q1 = dict(p); q2 = dict(p); q1[key] = p[key] + step; q2[key] = p[key] - step
        fd[key] = (Dtot(q1) - Dtot(q2))/(2*step)
    names = ['V', 'k', 'phi', 'h', 'hdot', 'hddot']
    def alloc_for(sv):
        nz = [nm for nm in names if abs(sv[nm]) > mp.mpf('1e-20')]
        n = len(nz); res = {}
        for nm in names:
            if nm not in nz:
                res[nm] = dict(single=None, equal_worst_case=None, equal_rss=None, note='zero sensitivity: unconstrained by D')
            else:
                res[nm] = dict(single=f12(dD/abs(sv[nm])), equal_worst_case=f12(dD/(n*abs(sv[nm]))), equal_rss=f12(dD/(mp.sqrt(n)*abs(sv[nm]))))
        return n, res
    n_t, al_t = alloc_for(st)
    n_m, al_m = alloc_for(s)
    pl = sens_paper_level(p)
    S.append(dict(case=p['name'], inputs=dict(lat_rad=f12(p['lat']), h_m=f12(p['h']), V_mps=f12(p['V']), k_rad=f12(p['k']), hddot_mps2=f12(p['hddot'])),
                  D_motion_mps2=f12(Dmotion(p)), D_height_mps2=f12(Dheight(p['lat'], p['h'])), D_total_mps2=f12(Dtot(p)),
                  partials_D_motion_exact=dict(dD_dV_per_s=f12(s['V']), dD_dk_mps2_per_rad=f12(s['k']), dD_dphi_mps2_per_rad=f12(s['phi']),
                                dD_dh_per_s2=f12(s['h']), dD_dhdot_per_s=0.0, dD_dhddot=1.0),
                  partials_height_term=dict(dDh_dh_per_s2=f12(sh['h']), dDh_dphi_mps2_per_rad=f12(sh['phi'])),
                  partials_D_total=dict(dD_dV_per_s=f12(st['V']), dD_dk_mps2_per_rad=f12(st['k']), dD_dphi_mps2_per_rad=f12(st['phi']),
                                dD_dh_per_s2=f12(st['h']), dD_dhdot_per_s=0.0, dD_dhddot=1.0),
                  finite_difference_check_D_total=dict(dD_dV=f12(fd['V']), dD_dk=f12(fd['k']), dD_dphi=f12(fd['lat']), dD_dh=f12(fd['h']), dD_dhddot=f12(fd['hddot'])),
                  partials_paper_level_spherical=dict((kk_, f12(vv)) for kk_, vv in pl.items()),
                  allowed_errors_for_deltaD_1mGal_D_total=dict(deltaD_mps2=1e-5, n_nonzero=n_t, per_parameter=al_t),
                  allowed_errors_for_deltaD_1mGal_D_motion_only=dict(deltaD_mps2=1e-5, n_nonzero=n_m, per_parameter=al_m)))
    print('sens', p['name'], {k_: float(v) for k_, v in st.items()}, {k_: float(v) for k_, v in fd.items()})
out['D_sensitivities'] = S

# ---------------- Gamma (horizontal specific force projected through tilt eps)
G = []
for (Om, phid, V, eps) in [(7.3e-5, 90.0, 78.0, 2.9e-4), (float(OM), 90.0, 78.0, math.radians(1/60)), (float(OM), 45.0, 250.0, math.radians(1/60))]:
    gam = 2*Om*V*math.sin(math.radians(phid))*eps
    G.append(dict(Omega3=Om, lat_deg=phid, V_mps=V, eps_rad=eps, fh_mps2=2*Om*V*math.sin(math.radians(phid)), Gamma_mps2=gam, Gamma_mGal=gam*1e5,
                  second_order_g_eps2_over_2_mps2=9.80665*eps**2/2))
out['Gamma_horizontal'] = G
print('Gamma', G)

# ---------------- single-axis model / two-position calibration / nulling
m, cdamp, kk, dk, x0 = 0.01, 1.0, 100.0, 0.01, 1e-7
out['single_axis_model'] = dict(inputs=dict(m_kg=m, c_Nspm=cdamp, k_Npm=kk, delta_k_Npm=dk, x0_m=x0),
    expected=dict(omega_n_radps=math.sqrt(kk/m), zeta=cdamp/(2*math.sqrt(kk*m)), static_gain_m_per_mps2=m/kk,
                  a0_mps2=kk/m*x0, a1_exact=kk/(kk+dk), a1_first_order=1-dk/kk, delta_a1_exact=kk/(kk+dk)-1, delta_a1_first_order=-dk/kk))
g = 9.80665
a0t, a1t = 5e-5*g, 1+1e-4
x1, x2 = a0t + a1t*g, a0t - a1t*g
out['two_position_calibration'] = [dict(inputs=dict(x1_mps2=x1, x2_mps2=x2, g_mps2=g), expected=dict(a0_mps2=(x1+x2)/2, a1=(x1-x2)/(2*g))),
    dict(note='orientation error 1 mrad -> relative projection error 1-cos(1e-3)', value=1-math.cos(1e-3)),
    dict(note='sigma_x = 5e-7 g (1 sigma) -> sigma_a0 = sigma_x/sqrt(2) [g]; sigma_a1 = sigma_x/(sqrt(2) g)', sigma_a0_g=5e-7/math.sqrt(2), sigma_a1=5e-7/math.sqrt(2)),
    dict(note='perpendicular nulling: delta = sigma_a0/g [rad]', delta_rad=3.5e-7, delta_mrad=3.5e-4, delta_arcsec=math.degrees(3.5e-7)*3600,
         delta_with_null_reading_noise_rad=math.sqrt((5e-7/math.sqrt(2))**2 + (5e-7)**2),
         delta_with_null_reading_noise_arcsec=math.degrees(math.sqrt((5e-7/math.sqrt(2))**2 + (5e-7)**2))*3600),
    dict(note='servo to x* = |f| (max-reading matching): residual angle theta = arccos((|f|-a0)/(a1 |f|))',
         a0_g=1e-5, a1=1.0, theta_rad=math.acos(1-1e-5))]

# ---------------- apparent vs true vertical angle
def theta_exact(fv, gv):
    fv, gv = np.array(fv, float), np.array(gv, float)
    return math.atan2(np.linalg.norm(np.cross(fv, gv)), float(np.dot(fv, gv)))
gv = [0, 0, 9.80665]
TH = []
for fv in [[0.01, -0.02, 9.80665], [0.05, 0.0, 9.70], [0, 0, 9.9]]:
    th = theta_exact(fv, gv); fn = np.linalg.norm(fv)
    TH.append(dict(f=fv, g=gv, theta_exact_rad=th, theta_small_sqrt_fx2_fy2_over_g=math.hypot(fv[0], fv[1])/9.80665,
                   theta_small_sqrt_fx2_fy2_over_absf=math.hypot(fv[0], fv[1])/fn,
                   theta_paper_eq1_arccos_fz_over_g=(math.acos(fv[2]/9.80665) if abs(fv[2]/9.80665) <= 1 else None)))
out['apparent_vertical_angle'] = TH

# ---------------- three-accelerometer direction error (physical formula) + Monte Carlo
def sigma2_phys(u, s_sa, s_a0, s_a1, convention='total'):
    S4 = float(np.sum(np.asarray(u)**4))
    s2 = s_sa**2/2 if convention == 'total' else s_sa**2
    return 2*s_a0**2 + s2*(1+S4) + s_a1**2*(1-S4)
def F_gamma(u):
    c2 = np.asarray(u)**2
    return 3*(c2[0]*c2[1] + c2[1]*c2[2] + c2[2]*c2[0])
def sigma2_paper(u, s_sa, s_a0, s_a1):
    return s_sa**2 + 4*s_a0**2 + s_a1**2*F_gamma(u)

rng = np.random.default_rng(1)
def mc(u, s_sa, s_a0, s_a1, n=400000, convention='total'):
    u = np.asarray(u, float); u /= np.linalg.norm(u)
    E = np.eye(3)
    x = np.zeros((n, 3))
    ssig = s_sa/math.sqrt(2) if convention == 'total' else s_sa
    for i in range(3):
        o = [j for j in range(3) if j != i]
        d = rng.normal(0, ssig, (n, 2))
        axis = E[i] + d[:, :1]*E[o[0]] + d[:, 1:]*E[o[1]]
        axis /= np.linalg.norm(axis, axis=1, keepdims=True)
        a0 = rng.normal(0, s_a0, n); a1 = 1 + rng.normal(0, s_a1, n)
        x[:, i] = a0 + a1*(axis @ u)
    est = x/np.linalg.norm(x, axis=1, keepdims=True)
    ang = np.arccos(np.clip(est @ u, -1, 1))
    return float(np.mean(ang**2))
ssa, sa0, sa1 = 1e-4, 5e-5, 1e-4
orients = dict(along_axis=[1, 0, 0], diagonal=[1/math.sqrt(3)]*3, plane_45=[1/math.sqrt(2), 1/math.sqrt(2), 0], random=[0.3, -0.5, 0.812403840463596])
TA = []
for nm, u in orients.items():
    u = np.array(u)/np.linalg.norm(u)
    rec = dict(orientation=nm, u=[float(v) for v in u], gamma_deg=[math.degrees(math.acos(v)) for v in u], F_gamma=float(F_gamma(u)), S4=float(np.sum(u**4)))
    for conv in ('total', 'per_component'):
        rec['sigma_phys_%s_mrad' % conv] = math.sqrt(sigma2_phys(u, ssa, sa0, sa1, conv))*1e3
        rec['sigma_MC_%s_mrad' % conv] = math.sqrt(mc(u, ssa, sa0, sa1, convention=conv))*1e3
    rec['sigma_paper_compatible_mrad'] = math.sqrt(sigma2_paper(u, ssa, sa0, sa1))*1e3
    TA.append(rec)
    print(rec)
out['three_accelerometer_direction_error'] = dict(inputs=dict(sigma_sa_rad=ssa, sigma_a0_g=sa0, sigma_a1=sa1), orientations=TA)


# ---------------- full specific-force vector, compensation and apparent-vertical angle for moving cases
FV = []
zeta, eta = mp.mpf('5e-5'), mp.mpf('-3e-5')
for p in [cases[0], cases[2], cases[4], cases[5]]:
    ex = D_nav_exact(p)
    pc, r0 = geoc(p['lat'])
    gph = somigliana(p['lat']) + Dheight(p['lat'], p['h'])   # gravity magnitude at the point (linear free-air)
    f = [gph*zeta + ex['D1'], gph*eta + ex['D2'], gph + ex['D']]
    fn = mp.sqrt(sum(x**2 for x in f))
    th = mp.atan2(mp.sqrt(f[0]**2 + f[1]**2), f[2])          # angle between f and the ellipsoid normal
    gs = [gph*zeta, gph*eta, gph]
    cr = [gs[1]*f[2]-gs[2]*f[1], gs[2]*f[0]-gs[0]*f[2], gs[0]*f[1]-gs[1]*f[0]]
    th_fg = mp.atan2(mp.sqrt(sum(x**2 for x in cr)), sum(a_*b_ for a_, b_ in zip(gs, f)))   # angle apparent vs true vertical
    FV.append(dict(case=p['name'], zeta_rad=f12(zeta), eta_rad=f12(eta), g_at_point_mps2=f12(gph),
                   f_mps2=[f12(x) for x in f], compensated_f_minus_D=[f12(f[0]-ex['D1']), f12(f[1]-ex['D2']), f12(f[2]-ex['D'])],
                   theta_f_vs_true_vertical_rad=f12(th_fg), theta_f_vs_ellipsoid_normal_rad=f12(th),
                   theta_small_angle_sqrt_D1sq_D2sq_over_g_rad=f12(mp.sqrt(ex['D1']**2 + ex['D2']**2)/gph)))
out['specific_force_vector'] = FV

with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'crates', 'accalign-core', 'tests', 'data', 'test_vectors.json'), 'w') as fh:
    json.dump(out, fh, indent=1)
print('written')
