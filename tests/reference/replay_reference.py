#!/usr/bin/env python3
"""An independent implementation of DESIGN.md §3 and the replay rule of §6,
written from the design text alone (standard library only), used to check
`tandem replay` column by column.

usage: replay_reference.py IN.csv OUT.csv [params.json] [--bap on|off] [--damping MODE]
"""
import csv
import json
import math
import sys

DEFAULTS = dict(mass_xy=13.0, inertia_theta=1.5, damping_xy=20.0, damping_theta=5.0,
                zeta_low=0.1, zeta_high=1.0, lambda_=3.0, k1=10.0, k2=1.0, f0=20.0,
                beta=0.04, kappa=20.0, f_min=-48.0, tau_v_max=20.0, v_max_xy=1.0,
                omega_max=3.52, bap=True, damping_mode="variable")
DT = 0.002


def load_params(argv):
    p = dict(DEFAULTS)
    args = list(argv)
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--bap":
            p["bap"] = args[i + 1] == "on"; i += 2; continue
        if a == "--damping":
            p["damping_mode"] = args[i + 1]; i += 2; continue
        with open(a) as fh:
            for k, v in json.load(fh).items():
                p["lambda_" if k == "lambda" else k] = v
        i += 1
    return p


def barrier(f, p):
    # h(y) = -ln sum exp(-y_i), around the minimum.
    m = min(f)
    e = [math.exp(-(x - m)) for x in f]
    s = sum(e)
    h = m - math.log(s)
    mu = [x / s for x in e]
    fm = h - p["f_min"]
    fe = max(fm, 1e-3 * p["f0"])
    if fe < p["f0"]:
        W = p["k1"] / 2 * (1 / fe - 1 / p["f0"]) ** 2 + p["k2"] / 2 * (fe - p["f0"]) ** 2
        dW = (p["k1"] / (p["f0"] * fe ** 3) + p["k2"]) * (fe - p["f0"])
    else:
        W = 0.0
        dW = 0.0
    bk = p["beta"] * p["kappa"]
    dfdth = [-bk, bk, bk, -bk]
    dfm_dth = sum(mu[i] * dfdth[i] for i in range(4))
    fv = -dW * dfm_dth if p["bap"] else 0.0
    fv = max(-p["tau_v_max"], min(p["tau_v_max"], fv))
    return fm, W, dW, fv


def main():
    inp, outp = sys.argv[1], sys.argv[2]
    p = load_params(sys.argv[3:])
    with open(inp, newline="") as fh:
        rd = csv.reader(fh, skipinitialspace=True)
        header = [h.strip() for h in next(rd)]
        col = {h: i for i, h in enumerate(header)}
        rows = []
        for r in rd:
            rows.append((float(r[col["time(sec)"]]),
                         [float(r[col[c]]) for c in ("f_x(N)", "f_y(N)", "tau_z(Nm)")],
                         [float(r[col["f_%d(N)" % i]]) for i in range(1, 5)]))
    M = [p["mass_xy"], p["mass_xy"], p["inertia_theta"]]
    D = [p["damping_xy"], p["damping_xy"], p["damping_theta"]]
    lim = [p["v_max_xy"], p["v_max_xy"], p["omega_max"]]
    v = [0.0, 0.0, 0.0]
    E = 0.0
    x = y = th = 0.0
    t0, tend = rows[0][0], rows[-1][0]
    held = 0
    detached = False
    out = []
    k = 0
    while True:
        t = t0 + k * DT
        if t > tend + 1e-9:
            break
        while held + 1 < len(rows) and rows[held + 1][0] <= t + 1e-9:
            held += 1
        _, uh, f = rows[held]
        detached = detached or min(f) < p["f_min"]
        P = sum(v[j] * uh[j] for j in range(3))
        if p["damping_mode"] == "variable":
            z = p["zeta_low"] + (p["zeta_high"] - p["zeta_low"]) * math.exp(-p["lambda_"] * max(0.0, P))
        elif p["damping_mode"] == "low":
            z = p["zeta_low"]
        else:
            z = p["zeta_high"]
        fm, W, dW, fv = barrier(f, p)
        u = [uh[0], uh[1], uh[2] + fv]
        vn = []
        for j in range(3):
            c = z * D[j]
            a = math.exp(-c * DT / M[j])
            vj = a * v[j] + (1 - a) * u[j] / c
            vn.append(max(-lim[j], min(lim[j], vj)))
        E += P * DT
        x += (math.cos(th) * vn[0] - math.sin(th) * vn[1]) * DT
        y += (math.sin(th) * vn[0] + math.cos(th) * vn[1]) * DT
        th += vn[2] * DT
        v = vn
        out.append([t, v[0], v[1], v[2], uh[0], uh[1], uh[2], x, y, th, P, z,
                    f[0], f[1], f[2], f[3], fm, fv, W, dW, E, 1.0 if detached else 0.0])
        k += 1
    names = ["time(sec)", "v_x(m/s)", "v_y(m/s)", "omega_z(rad/s)", "f_x(N)", "f_y(N)",
             "tau_z(Nm)", "p_x(m)", "p_y(m)", "theta_z(rad)", "Power(Watt)", "d_factor",
             "f_1(N)", "f_2(N)", "f_3(N)", "f_4(N)", "f_m(N)", "-f_v", "W(J)", "dW_dfm",
             "E(J)", "detached"]
    with open(outp, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for r in out:
            w.writerow([repr(v) for v in r])


if __name__ == "__main__":
    main()
