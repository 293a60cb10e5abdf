#!/usr/bin/python3
"""Independent SciPy peer of dva's dual-absorber design problem.

Written from the paper (Gebai, Hammoud, Hallal & Khachfe, "Tremor Reduction
at the Palm of a Parkinson's Patient Using Dynamic Vibration Absorber",
Bioengineering 3(3):18, 2016) and the project's model notes, NOT from dva's
source.  It reads no dva code and parses no problem file: the numbers below
are copied by hand from

    problems/gebai2016-design.cfg          (the design problem, --optimize)
    problems/gebai2016-physical-dual.cfg   (Table 2 beams at eq. 25, --check,
                                            run with stiffness_model
                                            euler-bernoulli)
    problems/gebai2016-dual.cfg            (Table 3 pendulums, --check)

Model
  5-DOF "gebai2016" formulation, linearised at shoulder 0, elbow 90, wrist 0
  deg.  q = [theta1 (shoulder), theta2 (elbow), theta3 (wrist), theta_a1,
  theta_a2]; the absorber angles are relative to the forearm.
  M: eq. (16) with the controller device m3 at l3 and both absorbers clamped
  at la.  K, C: eq. (17)-(18) (Table 1 muscles, c = beta k; c_a = beta_a k_a).
  Excitation eq. (27): 1 N m at shoulder and elbow at each of the first two
  natural frequencies of the arm alone (3-DOF, no device, no absorbers).
  Steady state X_k = (K - w_k^2 M + j w_k C)^-1 F_k (eq. 26); peak per DOF =
  sum_k |X_k|; reduction eq. (39) against the arm alone.
  Physical absorber: steel strip t x w x L, copper block (Table 2) centred at
  a from the clamp: m = block mass, arm = a, k_x = 3EI/a^3, k_a = k_x a^2,
  c_a = beta k_a; sigma = k_a theta_peak (t/2)/I; fully reversed fatigue
  n_f = Se/sigma, yield n_y = Sy/sigma.

Usage
  /usr/bin/python3 bench/peer/scipy_peer.py --check [--dva PATH]
  /usr/bin/python3 bench/peer/scipy_peer.py --optimize N [--seed S]
  /usr/bin/python3 bench/peer/scipy_peer.py --dva-optimum DIR
  /usr/bin/python3 bench/peer/scipy_peer.py --eval x1 ... x8
Needs python3-numpy and python3-scipy (Debian).  Not used by build or tests.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

try:
    import numpy as np
    import scipy.linalg
    from scipy.optimize import minimize
except ImportError as exc:  # pragma: no cover
    sys.exit("scipy_peer: needs numpy and scipy (apt-get install python3-numpy "
             "python3-scipy; run it with /usr/bin/python3 if another python3 "
             "shadows the system one): %s" % exc)

# --------------------------------------------------------------------------
# Problem data (hand-copied from problems/gebai2016-design.cfg; the arm,
# excitation, device and materials are identical in gebai2016-dual.cfg and
# gebai2016-physical-dual.cfg).
# --------------------------------------------------------------------------
# segments: upper arm, forearm, palm (mass kg, inertia kg m^2, length m, com m)
M1, I1, L1, A1 = 2.070, 0.0228, 0.34280, 0.14946
M2, I2, L2, A2 = 1.160, 0.0082, 0.31113, 0.13379
M4, I4, L4, A4 = 0.540, 0.0012, 0.16559, 0.08379
# muscles (Table 1): shoulder, elbow, biceps (spans both), wrist
K_SH, K_EL, K_BI, K_WR = 180.0, 70.0, 40.0, 10.0
B_SH, B_EL, B_BI, B_WR = 0.002, 0.002, 0.002, 0.001
# controller device on the forearm, absorber clamp on the forearm
M3, L3 = 0.052, 0.2007
LA = 0.2007
# materials: steel301 beam, copper block
E_STEEL, RHO_STEEL, SUT, SY = 189.6e9, 7800.0, 1379e6, 1138e6
RHO_CU = 8900.0
# endurance limit: Se' = 0.5 Sut (Sut <= 1400 MPa), machined surface
# 4.51 Sut_MPa^-0.265, reliability 90 % 0.897, size 1 (d_e < 7.62 mm),
# load 1 (bending), temperature 1.  = 410.694 MPa (paper: 410.67 MPa)
SE = 0.5 * SUT * (4.51 * (SUT / 1e6) ** -0.265) * 0.897
# beam thickness (Table 2: 0.03 cm)
T_BEAM = 0.0003
# copper blocks (Table 2): length along the beam, width, height
TIP = [(0.0224, 0.023, 0.023),   # absorber1
       (0.024, 0.020, 0.020)]    # absorber2
TIP_MASS = [RHO_CU * l * w * h for (l, w, h) in TIP]
TIP_LEN = [t[0] for t in TIP]
# design variables of gebai2016-design.cfg, in this order
VAR_NAMES = ["absorber1.beam.length", "absorber1.beam.width",
             "absorber1.mass_position", "absorber1.beta",
             "absorber2.beam.length", "absorber2.beam.width",
             "absorber2.mass_position", "absorber2.beta"]
LB = np.array([0.03, 0.002, 0.0112, 0.0002, 0.03, 0.002, 0.012, 0.0002])
UB = np.array([0.1104, 0.04, 0.1104, 0.05, 0.1104, 0.04, 0.1104, 0.05])
SF_MIN = 1.5  # fatigue_sf_min = yield_sf_min = 1.5
# the design of gebai2016-physical-dual.cfg (Table 2 beams, eq. 25 positions)
PHYSICAL_DUAL = np.array([0.090, 0.024, 0.0776, 0.0002,
                          0.075, 0.018, 0.0531, 0.0002])
# the pendulums of gebai2016-dual.cfg (Table 3): mass, arm, k_a, beta
PENDULUM_DUAL = [(0.105239, 0.0776, 0.3184, 0.0002),
                 (0.085044, 0.0531, 0.2662, 0.0002)]
JOINTS = ["shoulder", "elbow", "wrist"]
DEG = 180.0 / math.pi

# --------------------------------------------------------------------------
# Model
# --------------------------------------------------------------------------


def mass_matrix(m3, l3, absorbers):
    """Eq. (16).  absorbers: list of (m_a, la, a) (may be empty).  Returns
    the (3 + n) x (3 + n) mass matrix."""
    n = 3 + len(absorbers)
    M = np.zeros((n, n))
    j2 = I2 + M2 * A2 ** 2
    m12 = j2 + m3 * l3 ** 2 + M4 * (L2 ** 2 + A4 ** 2 + 2 * L2 * A4)
    m11 = (I1 + M1 * A1 ** 2) + j2 + M2 * L1 ** 2 + m3 * (L1 ** 2 + l3 ** 2) \
        + M4 * (L1 ** 2 + L2 ** 2 + A4 ** 2 + 2 * L2 * A4)
    m13 = M4 * (A4 ** 2 + L2 * A4)
    for i, (ma, la, a) in enumerate(absorbers):
        m11 += ma * (L1 ** 2 + la ** 2 + a ** 2 + 2 * la * a)
        m12 += ma * (la ** 2 + a ** 2 + 2 * la * a)
        c = ma * (a ** 2 + la * a)
        k = 3 + i
        M[0, k] = M[k, 0] = c
        M[1, k] = M[k, 1] = c
        M[k, k] = ma * a ** 2
    M[0, 0] = m11
    M[0, 1] = M[1, 0] = m12
    M[1, 1] = m12                      # M22 = M12 (eq. 16)
    M[0, 2] = M[2, 0] = m13
    M[1, 2] = M[2, 1] = m13
    M[2, 2] = I4 + M4 * A4 ** 2
    return M


def stiffness_damping(ka_ca):
    """Eq. (17)-(18).  ka_ca: list of (k_a, c_a)."""
    n = 3 + len(ka_ca)
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    cs, ce, cb, cw = B_SH * K_SH, B_EL * K_EL, B_BI * K_BI, B_WR * K_WR
    K[0, 0], K[0, 1], K[1, 0], K[1, 1], K[2, 2] = \
        K_SH + K_BI, K_BI, K_BI, K_EL + K_BI, K_WR
    C[0, 0], C[0, 1], C[1, 0], C[1, 1], C[2, 2] = cs + cb, cb, cb, ce + cb, cw
    for i, (ka, ca) in enumerate(ka_ca):
        K[3 + i, 3 + i] = ka
        C[3 + i, 3 + i] = ca
    return K, C


def natural_frequencies_hz(M, K):
    w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
    return np.sqrt(np.abs(w2)) / (2 * math.pi)


def harmonic_amplitudes(M, K, C, omegas):
    """|X_k| for each excitation frequency (rows) and DOF (columns); F_k has
    1 N m at shoulder and at elbow (eq. 27)."""
    n = M.shape[0]
    w = np.asarray(omegas)[:, None, None]
    Z = K[None] - w ** 2 * M[None] + 1j * w * C[None]
    F = np.zeros((len(omegas), n, 1), dtype=complex)
    F[:, 0, 0] = 1.0
    F[:, 1, 0] = 1.0
    return np.abs(np.linalg.solve(Z, F)[:, :, 0])


# the arm alone: no device, no absorbers
_M_ARM = mass_matrix(0.0, L3, [])
_K_ARM, _C_ARM = stiffness_damping([])
ARM_HZ = natural_frequencies_hz(_M_ARM, _K_ARM)
OMEGAS = 2 * math.pi * ARM_HZ[:2]
_X_ARM = harmonic_amplitudes(_M_ARM, _K_ARM, _C_ARM, OMEGAS)   # (2, 3)
ARM_PEAK = _X_ARM.sum(axis=0)                                  # rad
ARM_ENV_MIN = np.abs(_X_ARM[0] - _X_ARM[1])

# fast path for the optimiser: the constant part of the 5-DOF system
_M_BASE = mass_matrix(M3, L3, [(0.0, LA, 0.0), (0.0, LA, 0.0)])
_K_BASE, _C_BASE = stiffness_damping([(0.0, 0.0), (0.0, 0.0)])
_W = OMEGAS[:, None, None]
_Z_BASE = _K_BASE[None] - _W ** 2 * _M_BASE[None] + 1j * _W * _C_BASE[None]
_F = np.zeros((2, 5), dtype=complex)
_F[:, 0] = 1.0
_F[:, 1] = 1.0
_W2 = OMEGAS ** 2
_JW = 1j * OMEGAS


def pendulum_response(pends):
    """pends: [(m_a, a, k_a, c_a)] x 2.  Returns |X| of shape (2, 5)
    (harmonic x DOF).  Same model as mass_matrix/stiffness_damping, with
    the absorber terms added to a precomputed base."""
    Z = _Z_BASE.copy()
    for i, (ma, a, ka, ca) in enumerate(pends):
        k = 3 + i
        d11 = ma * (L1 ** 2 + LA ** 2 + a ** 2 + 2 * LA * a)
        d12 = ma * (LA ** 2 + a ** 2 + 2 * LA * a)
        c = ma * (a ** 2 + LA * a)
        Z[:, 0, 0] -= _W2 * d11
        Z[:, 0, 1] -= _W2 * d12
        Z[:, 1, 0] -= _W2 * d12
        Z[:, 1, 1] -= _W2 * d12
        Z[:, 0, k] = Z[:, k, 0] = -_W2 * c
        Z[:, 1, k] = Z[:, k, 1] = -_W2 * c
        Z[:, k, k] = ka - _W2 * ma * a ** 2 + _JW * ca
    return np.abs(np.linalg.solve(Z, _F))


def physical_pendulum(x, i):
    """Absorber i (0, 1) of design x -> (m_a, a, k_a, c_a, I)."""
    L, w, a, beta = x[4 * i:4 * i + 4]
    inertia = w * T_BEAM ** 3 / 12.0
    kx = 3.0 * E_STEEL * inertia / a ** 3
    ka = kx * a * a
    return TIP_MASS[i], a, ka, beta * ka, inertia


def constraints_abs(x, theta_peak=None):
    """All constraints of gebai2016-design.cfg as g(x) >= 0, in absolute
    design terms: [n_f1 - 1.5, n_y1 - 1.5, a1 - tl1/2, L1 - a1 - tl1/2,
    0.31113 - 0.2007 - L1, same for absorber 2] (safety factors
    dimensionless, geometry in metres)."""
    g = np.empty(10)
    if theta_peak is None:
        theta_peak = _fast_eval(x)[1]
    for i in range(2):
        L, w, a, beta = x[4 * i:4 * i + 4]
        _, _, ka, _, inertia = physical_pendulum(x, i)
        sigma = ka * theta_peak[i] * (T_BEAM / 2.0) / inertia
        g[5 * i + 0] = SE / sigma - SF_MIN
        g[5 * i + 1] = SY / sigma - SF_MIN
        g[5 * i + 2] = a - TIP_LEN[i] / 2.0
        g[5 * i + 3] = L - (a + TIP_LEN[i] / 2.0)
        g[5 * i + 4] = L2 - (LA + L)
    return g


CONSTRAINT_NAMES = []
for _n in ("absorber1", "absorber2"):
    CONSTRAINT_NAMES += [_n + " fatigue_sf >= 1.5", _n + " yield_sf >= 1.5",
                         _n + " block after clamp", _n + " block on beam",
                         _n + " beam on forearm"]


def _fast_eval(x):
    """(wrist reduction %, absorber peak angles rad) of design x."""
    p1 = physical_pendulum(x, 0)[:4]
    p2 = physical_pendulum(x, 1)[:4]
    X = pendulum_response([p1, p2])
    peak = X.sum(axis=0)
    red = 100.0 * (ARM_PEAK[2] - peak[2]) / ARM_PEAK[2]
    return red, peak[3:5]


def evaluate_pendulums(pends, beams=None):
    """Full evaluation.  pends: [(m_a, a, k_a, c_a)] x 2; beams: optional
    [(inertia, t)] x 2 for the stresses.  Returns a dict of figures."""
    X = pendulum_response(pends)
    peak = X.sum(axis=0)
    env = np.abs(X[0] - X[1])
    M = mass_matrix(M3, L3, [(p[0], LA, p[1]) for p in pends])
    K, _ = stiffness_damping([(p[2], p[3]) for p in pends])
    out = {
        "excitation_hz": list(ARM_HZ[:2]),
        "arm_hz": list(ARM_HZ),
        "controlled_hz": list(natural_frequencies_hz(M, K)),
        "joints": {},
        "absorbers": [],
    }
    for j, name in enumerate(JOINTS):
        out["joints"][name] = {
            "uncontrolled_peak_deg": ARM_PEAK[j] * DEG,
            "controlled_peak_deg": peak[j] * DEG,
            "reduction_pct": 100.0 * (ARM_PEAK[j] - peak[j]) / ARM_PEAK[j],
            "uncontrolled_envelope_min_deg": ARM_ENV_MIN[j] * DEG,
            "controlled_envelope_min_deg": env[j] * DEG,
        }
    for i, (ma, a, ka, ca) in enumerate(pends):
        ab = {
            "mass_kg": ma, "arm_m": a, "stiffness_nm_per_rad": ka,
            "damping_nms_per_rad": ca,
            "frequency_hz": math.sqrt(ka / (ma * a * a)) / (2 * math.pi),
            "angle_peak_deg": peak[3 + i] * DEG,
            "angle_envelope_min_deg": env[3 + i] * DEG,
        }
        if beams is not None:
            inertia, t = beams[i]
            sigma = ka * peak[3 + i] * (t / 2.0) / inertia
            ab.update({
                "stress_max_mpa": sigma / 1e6,
                "endurance_limit_mpa": SE / 1e6,
                "fatigue_sf": SE / sigma,
                "yield_sf": SY / sigma,
            })
        out["absorbers"].append(ab)
    return out


def evaluate_design(x):
    """Evaluate one design of gebai2016-design.cfg (x in VAR_NAMES order,
    SI units): wrist reduction, per-joint reductions, per-absorber fatigue
    and yield factors and angles, and the constraints."""
    x = np.asarray(x, dtype=float)
    pends, beams = [], []
    for i in range(2):
        ma, a, ka, ca, inertia = physical_pendulum(x, i)
        pends.append((ma, a, ka, ca))
        beams.append((inertia, T_BEAM))
    out = evaluate_pendulums(pends, beams)
    out["wrist_reduction_pct"] = out["joints"]["wrist"]["reduction_pct"]
    g = constraints_abs(x)
    out["constraints"] = dict(zip(CONSTRAINT_NAMES, g.tolist()))
    out["feasible"] = bool(np.all(g >= -1e-9))
    return out


# --------------------------------------------------------------------------
# --check: compare with dva analyze --json
# --------------------------------------------------------------------------

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DEFAULT_DVA = os.path.join(ROOT, "build", "src", "cli", "dva")


def run_dva_analyze(dva, cfg, sets=()):
    cmd = [dva, "analyze", cfg, "--json"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError("dva failed (%d): %s\n%s" % (r.returncode,
                           " ".join(cmd), r.stderr))
    return json.loads(r.stdout)


def flatten_dva(d):
    f = {}
    for k, v in enumerate(d["excitation_hz"]):
        f["excitation_hz[%d]" % k] = v
    for k, v in enumerate(d["natural_frequencies_hz"]["arm"]):
        f["arm_hz[%d]" % k] = v
    for k, v in enumerate(d["natural_frequencies_hz"]["controlled"]):
        f["controlled_hz[%d]" % k] = v
    for j in d["joints"]:
        for key in ("uncontrolled_peak_deg", "controlled_peak_deg",
                    "reduction_pct", "uncontrolled_envelope_min_deg",
                    "controlled_envelope_min_deg"):
            f["%s.%s" % (j["name"], key)] = j[key]
    for i, a in enumerate(d["absorbers"]):
        for key in ("mass_kg", "arm_m", "stiffness_nm_per_rad",
                    "damping_nms_per_rad", "frequency_hz", "angle_peak_deg",
                    "angle_envelope_min_deg", "stress_max_mpa",
                    "endurance_limit_mpa", "fatigue_sf", "yield_sf"):
            if key in a and a[key] is not None:
                f["absorber%d.%s" % (i + 1, key)] = a[key]
    return f


def flatten_peer(p):
    f = {}
    for k, v in enumerate(p["excitation_hz"]):
        f["excitation_hz[%d]" % k] = v
    for k, v in enumerate(p["arm_hz"]):
        f["arm_hz[%d]" % k] = v
    for k, v in enumerate(p["controlled_hz"]):
        f["controlled_hz[%d]" % k] = v
    for name, j in p["joints"].items():
        for key, v in j.items():
            f["%s.%s" % (name, key)] = v
    for i, a in enumerate(p["absorbers"]):
        for key, v in a.items():
            f["absorber%d.%s" % (i + 1, key)] = v
    return f


def rel_diff(a, b):
    den = max(abs(a), abs(b))
    return 0.0 if den == 0 else abs(a - b) / den


def design_sets(x):
    return ["absorbers.%s=%r" % (n, float(v)) for n, v in zip(VAR_NAMES, x)]


def random_design(rng):
    """Uniform in the bounds of gebai2016-design.cfg, with the block kept on
    the beam (mass_position <= length - tip/2) so the design is buildable;
    the safety factors are left free."""
    x = LB + rng.random(8) * (UB - LB)
    for i in range(2):
        hi = min(UB[4 * i + 2], x[4 * i] - TIP_LEN[i] / 2.0)
        x[4 * i + 2] = LB[4 * i + 2] + rng.random() * (hi - LB[4 * i + 2])
    return x


def check(dva, n_random, seed, tol):
    prob = os.path.join(ROOT, "problems")
    cases = []
    pends = [(m, a, k, b * k) for (m, a, k, b) in PENDULUM_DUAL]
    cases.append(("gebai2016-dual.cfg", os.path.join(prob, "gebai2016-dual.cfg"),
                  [], evaluate_pendulums(pends)))
    # the problem file builds its beams as built (stiffness_model "fe", the
    # default for beams since issue 10); the peer has eq. 25's closed form
    closed_form = ["absorbers.%d.stiffness_model=euler-bernoulli" % i
                   for i in range(2)]
    cases.append(("gebai2016-physical-dual.cfg",
                  os.path.join(prob, "gebai2016-physical-dual.cfg"),
                  closed_form, evaluate_design(PHYSICAL_DUAL)))
    rng = np.random.default_rng(seed)
    design_cfg = os.path.join(prob, "gebai2016-design.cfg")
    for r in range(n_random):
        x = random_design(rng)
        cases.append(("random design %d" % r, design_cfg, design_sets(x),
                      evaluate_design(x)))

    worst = {}          # figure -> (rel diff, case, peer, dva)
    per_case = []
    for label, cfg, sets, peer in cases:
        d = flatten_dva(run_dva_analyze(dva, cfg, sets))
        p = flatten_peer(peer)
        missing = sorted(set(d) ^ set(p))
        case_worst = (0.0, None)
        for key in sorted(set(d) & set(p)):
            rd = rel_diff(p[key], d[key])
            if key not in worst or rd > worst[key][0]:
                worst[key] = (rd, label, p[key], d[key])
            if rd > case_worst[0]:
                case_worst = (rd, key)
        per_case.append((label, case_worst, missing,
                         p["wrist.reduction_pct"], d["wrist.reduction_pct"]))

    print("peer vs dva analyze --json: %d cases (2 bundled files + %d random "
          "designs of gebai2016-design.cfg, seed %d)" % (len(cases), n_random,
                                                         seed))
    print("\nper case: wrist reduction (peer / dva) and the largest relative "
          "difference")
    for label, (rd, key), missing, pw, dw in per_case:
        print("  %-28s %9.5f %% / %9.5f %%   max rel %.2e (%s)%s" % (
            label, pw, dw, rd, key,
            ("  [only one side: %s]" % ", ".join(missing)) if missing else ""))
    print("\nper figure: largest relative difference over all cases")
    bad = []
    for key in sorted(worst, key=lambda k: -worst[k][0]):
        rd, label, pv, dv = worst[key]
        flag = "" if rd <= tol else "   <-- exceeds %.0e" % tol
        if rd > tol:
            bad.append(key)
        print("  %-42s %.2e  (%s: peer %.15g, dva %.15g)%s" % (
            key, rd, label, pv, dv, flag))
    overall = max(v[0] for v in worst.values())
    print("\nlargest relative difference overall: %.2e" % overall)
    if bad:
        print("DISAGREEMENT: %d figure(s) differ by more than %.0e: %s" % (
            len(bad), tol, ", ".join(bad)))
    else:
        print("AGREEMENT: every figure within %.0e relative" % tol)
    # one case per file or design, for the test suite's count
    failed = sum(1 for _, (rd, _), _, _, _ in per_case if rd > tol)
    print("%d passed, %d failed" % (len(per_case) - failed, failed))
    return 1 if bad else 0


# --------------------------------------------------------------------------
# --optimize N: multistart SLSQP
# --------------------------------------------------------------------------

def optimize(n_starts, seed, maxiter, ftol, margin, verbose):
    span = UB - LB
    cache = {}
    nevals = [0]

    def ev(z):
        key = z.tobytes()
        r = cache.get(key)
        if r is None:
            x = LB + z * span
            red, th = _fast_eval(x)
            nevals[0] += 1
            g = constraints_abs(x, th)
            # SLSQP form: fun(z) >= 0, all terms O(1): safety factors
            # relative to 1.5, geometry in units of 0.1 m
            gs = g.copy()
            gs[[0, 1, 5, 6]] -= margin
            gs[[0, 1, 5, 6]] /= SF_MIN
            gs[[2, 3, 4, 7, 8, 9]] /= 0.1
            if len(cache) > 64:
                cache.clear()
            r = cache[key] = (red, gs, g)
        return r

    obj = lambda z: -ev(z)[0] / 100.0
    con = {"type": "ineq", "fun": lambda z: ev(z)[1]}
    bounds = [(0.0, 1.0)] * 8
    rng = np.random.default_rng(seed)
    best = None
    n_feasible = 0
    t0 = time.perf_counter()
    results = []
    for s in range(n_starts):
        z0 = rng.random(8)
        res = minimize(obj, z0, method="SLSQP", bounds=bounds,
                       constraints=[con],
                       options={"maxiter": maxiter, "ftol": ftol})
        z = np.clip(res.x, 0.0, 1.0)
        red, _, g = ev(z)
        feas = bool(np.all(g >= -1e-9))
        n_feasible += feas
        results.append((s, feas, red, res.status, res.nit))
        if verbose:
            print("  start %3d: %s %9.5f %%  status %d (%s) nit %d  min g %.2e"
                  % (s, "feasible  " if feas else "infeasible", red,
                     res.status, res.message, res.nit, g.min()))
        if feas and (best is None or red > best[0]):
            best = (red, LB + z * span, s)
    wall = time.perf_counter() - t0

    print("peer multistart SLSQP on gebai2016-design.cfg: %d starts, seed %d, "
          "maxiter %d, ftol %g, safety-factor margin %g"
          % (n_starts, seed, maxiter, ftol, margin))
    print("wall time: %.3f s (%d model evaluations, %.1f us per evaluation "
          "incl. SciPy overhead)" % (wall, nevals[0], 1e6 * wall / max(1, nevals[0])))
    print("feasible starts: %d of %d" % (n_feasible, n_starts))
    if best is None:
        print("no feasible design found")
        return 1
    red, x, s = best
    print("best feasible wrist reduction: %.10f %% (start %d)" % (red, s))
    print("best design:")
    for n, v in zip(VAR_NAMES, x):
        print("  %-26s %.12g" % (n, v))
    e = evaluate_design(x)
    print_eval(e)
    print("as dva --set: " + " ".join("--set " + s for s in design_sets(x)))
    return 0


def print_eval(e):
    print("  reductions: " + ", ".join("%s %.6f %%" % (j, e["joints"][j]["reduction_pct"])
                                      for j in JOINTS))
    for i, a in enumerate(e["absorbers"]):
        print("  absorber%d: angle peak %.6f deg, freq %.6f Hz, stress %.3f MPa, "
              "n_f %.9f, n_y %.9f" % (i + 1, a["angle_peak_deg"], a["frequency_hz"],
                                      a["stress_max_mpa"], a["fatigue_sf"], a["yield_sf"]))
    print("  constraints (g >= 0, absolute: safety factor - 1.5, geometry in m):")
    for n, v in e["constraints"].items():
        print("    %-32s %+.6e" % (n, v))
    print("  feasible (all g >= -1e-9): %s" % e["feasible"])


def dva_optimum(dva, outdir):
    """Run dva optimize on gebai2016-design.cfg, evaluate its best design in
    the peer model and print both sides' figures and constraints."""
    cfg = os.path.join(ROOT, "problems", "gebai2016-design.cfg")
    cmd = [dva, "optimize", cfg, "--json", "-o", outdir, "--quiet"]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        print("dva optimize failed (%d): %s" % (r.returncode, r.stderr))
        return 1
    d = json.loads(r.stdout)
    b = d["best"]
    vals = {"%s.%s" % (v["absorber"], v["key"]): v["value"] for v in b["variables"]}
    x = np.array([vals[n] for n in VAR_NAMES])
    print("dva optimize: %d starts, %d evaluations, %.4f s (dva's figure), "
          "%.3f s wall incl. process start" % (d["starts"], d["evaluations"],
                                              d["seconds"], wall))
    print("dva best.objective: %.10f %% (start %s)" % (b["objective"], b.get("start")))
    print("dva best design:")
    for n in VAR_NAMES:
        print("  %-26s %.12g" % (n, vals[n]))
    print("dva's own figures: " + ", ".join(
        "%s n_f %.10f n_y %.10f" % (a["name"], a["fatigue_sf"], a["yield_sf"])
        for a in b["absorbers"]) + "; active: " + ", ".join(b.get("active_constraints", [])))
    e = evaluate_design(x)
    print("the same design in the peer model: wrist reduction %.10f %% "
          "(rel diff to dva %.2e)" % (e["wrist_reduction_pct"],
                                       rel_diff(e["wrist_reduction_pct"], b["objective"])))
    print_eval(e)
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--check", action="store_true",
                    help="compare with dva analyze --json")
    ap.add_argument("--optimize", type=int, metavar="N",
                    help="multistart SLSQP with N starts")
    ap.add_argument("--eval", type=float, nargs=8, metavar="X",
                    help="evaluate one design (%s)" % ", ".join(VAR_NAMES))
    ap.add_argument("--dva-optimum", metavar="DIR",
                    help="run dva optimize -o DIR on gebai2016-design.cfg and "
                    "evaluate its best design in the peer")
    ap.add_argument("--dva", default=DEFAULT_DVA, help="dva binary")
    ap.add_argument("--random", type=int, default=20,
                    help="random designs in --check (default 20)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--tol", type=float, default=1e-9,
                    help="relative tolerance of --check (default 1e-9)")
    ap.add_argument("--maxiter", type=int, default=100,
                    help="SLSQP maxiter (SciPy default 100)")
    ap.add_argument("--ftol", type=float, default=1e-10,
                    help="SLSQP ftol (default 1e-10; SciPy's 1e-6 lets SLSQP "
                    "stop with constraint violations up to ~1e-6, which the "
                    "1e-9 feasibility test rejects)")
    ap.add_argument("--margin", type=float, default=0.0,
                    help="ask SLSQP for safety factors >= 1.5 + MARGIN")
    ap.add_argument("-v", "--verbose", action="store_true")
    a = ap.parse_args()
    rc = 0
    if a.eval is not None:
        e = evaluate_design(a.eval)
        print("wrist reduction: %.10f %%" % e["wrist_reduction_pct"])
        print_eval(e)
    if a.check:
        rc |= check(a.dva, a.random, a.seed, a.tol)
    if a.optimize is not None:
        rc |= optimize(a.optimize, a.seed, a.maxiter, a.ftol, a.margin,
                       a.verbose)
    if a.dva_optimum:
        rc |= dva_optimum(a.dva, a.dva_optimum)
    if (a.eval is None and not a.check and a.optimize is None
            and not a.dva_optimum):
        ap.print_help()
    return rc


if __name__ == "__main__":
    sys.exit(main())
