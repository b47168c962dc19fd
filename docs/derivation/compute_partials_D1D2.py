# Verify hand-derived partial derivatives of D1, D2 (exact ellipsoidal forms) with sympy; append to test_vectors.json
import os
import json, sympy as sp
V, k, Vd, kd, phi, h, hd, hdd = sp.symbols('V k Vdot kdot phi h hdot hddot', real=True)
a = sp.Float(6378137.0, 30); fl = 1/sp.Float('298.257223563', 30); e2 = fl*(2-fl); Om = sp.Float('7.292115e-5', 30)
w = sp.sqrt(1 - e2*sp.sin(phi)**2); M = a*(1-e2)/w**3; N = a/w
VN, VE = V*sp.cos(k), V*sp.sin(k)
VNd = Vd*sp.cos(k) - V*kd*sp.sin(k); VEd = Vd*sp.sin(k) + V*kd*sp.cos(k)
D  = hdd - VN**2/(M+h) - VE**2/(N+h) - 2*Om*VE*sp.cos(phi)
D1 = VNd + VN*hd/(M+h) + VE**2*sp.tan(phi)/(N+h) + 2*Om*VE*sp.sin(phi)
D2 = VEd + VE*hd/(N+h) - VN*VE*sp.tan(phi)/(N+h) - 2*Om*VN*sp.sin(phi) + 2*Om*hd*sp.cos(phi)
Mp, Np = sp.diff(M, phi), sp.diff(N, phi)
hand = {
 'D1': {'V': -kd*sp.sin(k) + sp.cos(k)*hd/(M+h) + 2*V*sp.sin(k)**2*sp.tan(phi)/(N+h) + 2*Om*sp.sin(k)*sp.sin(phi),
        'k': -Vd*sp.sin(k) - V*kd*sp.cos(k) - V*sp.sin(k)*hd/(M+h) + V**2*sp.sin(2*k)*sp.tan(phi)/(N+h) + 2*Om*V*sp.cos(k)*sp.sin(phi),
        'phi': -VN*hd*Mp/(M+h)**2 + VE**2*(1/sp.cos(phi)**2/(N+h) - sp.tan(phi)*Np/(N+h)**2) + 2*Om*VE*sp.cos(phi),
        'h': -VN*hd/(M+h)**2 - VE**2*sp.tan(phi)/(N+h)**2, 'hdot': VN/(M+h), 'hddot': 0, 'Vdot': sp.cos(k), 'kdot': -V*sp.sin(k)},
 'D2': {'V': kd*sp.cos(k) + sp.sin(k)*hd/(N+h) - V*sp.sin(2*k)*sp.tan(phi)/(N+h) - 2*Om*sp.cos(k)*sp.sin(phi),
        'k': Vd*sp.cos(k) - V*kd*sp.sin(k) + V*sp.cos(k)*hd/(N+h) - V**2*sp.cos(2*k)*sp.tan(phi)/(N+h) + 2*Om*V*sp.sin(k)*sp.sin(phi),
        'phi': -VE*hd*Np/(N+h)**2 - VN*VE*(1/sp.cos(phi)**2/(N+h) - sp.tan(phi)*Np/(N+h)**2) - 2*Om*VN*sp.cos(phi) - 2*Om*hd*sp.sin(phi),
        'h': -VE*hd/(N+h)**2 + VN*VE*sp.tan(phi)/(N+h)**2, 'hdot': VE/(N+h) + 2*Om*sp.cos(phi), 'hddot': 0, 'Vdot': sp.sin(k), 'kdot': V*sp.cos(k)},
}
syms = {'V': V, 'k': k, 'phi': phi, 'h': h, 'hdot': hd, 'hddot': hdd, 'Vdot': Vd, 'kdot': kd}
pt = {V: 230, k: sp.rad(235), Vd: sp.Float('0.8'), kd: sp.Float('0.01'), phi: sp.rad(sp.Float('-33.9')), h: 8000, hd: -7, hdd: sp.Float('-0.3')}
res = {}
maxrel = 0
for name, expr in [('D1', D1), ('D2', D2)]:
    res[name] = {}
    for p, s in syms.items():
        exact = sp.N(sp.diff(expr, s).subs(pt), 20)
        hv = sp.N(sp.sympify(hand[name][p]).subs(pt), 20)
        res[name]['d%s_d%s' % (name, p)] = float(exact)
        if abs(exact) > 0:
            maxrel = max(maxrel, abs(float((hv-exact)/exact)))
        elif abs(hv) > 1e-30:
            maxrel = 1
print('max relative mismatch hand vs sympy:', maxrel)
d = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'crates', 'accalign-core', 'tests', 'data', 'test_vectors.json')))
d['D1_D2_sensitivities'] = dict(case='general_manoeuvre_south', inputs=dict(V_mps=230, k_rad=float(sp.N(sp.rad(235))), Vdot_mps2=0.8, kdot_radps=0.01,
    lat_rad=float(sp.N(sp.rad(sp.Float('-33.9')))), h_m=8000, hdot_mps=-7, hddot_mps2=-0.3),
    units='dD/dV [1/s], dD/dk [m/s^2/rad], dD/dphi [m/s^2/rad], dD/dh [1/s^2], dD/dhdot [1/s], dD/dVdot [-], dD/dkdot [m/s/rad]',
    partials=res, hand_formulas_max_relative_mismatch=maxrel)
json.dump(d, open(os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'crates', 'accalign-core', 'tests', 'data', 'test_vectors.json'), 'w'), indent=1)
print(json.dumps(res, indent=1))
