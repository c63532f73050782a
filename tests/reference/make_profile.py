#!/usr/bin/env python3
"""Writes the replay fixture: a person pulling forward, then turning the
object hard enough to bring the right chambers near f_min, sampled at 10 Hz
with jittered timestamps (so sample-and-hold and the 1e-9 slack matter), in
the authors' column format with spaces after commas."""
import math
import random

random.seed(7)
print("time(sec), f_x(N), f_y(N), tau_z(Nm), f_1(N), f_2(N), f_3(N), f_4(N)")
t = 0.0
while t < 12.0:
    pull = 12.0 * math.sin(math.pi * min(t, 4.0) / 4.0) if t < 4.0 else -3.0 * math.exp(-(t - 4.0))
    tau = 0.0 if t < 5.0 else 2.3 * math.sin(math.pi * (t - 5.0) / 6.0)
    base = -pull / 4.0
    d = tau / (2 * 0.028)
    f = [base + d, base - d, base - d, base + d]
    f = [x + random.uniform(-0.3, 0.3) for x in f]
    # u_h as the MIGHTY map gives it: [-sum f, 0, sum y_i f_i].
    fx = -sum(f)
    tz = 0.014 * (f[0] - f[1] - f[2] + f[3])
    print(f"{t!r}, {fx!r}, 0.0, {tz!r}, {f[0]!r}, {f[1]!r}, {f[2]!r}, {f[3]!r}")
    t = round(t + 0.1, 6) + random.choice([0.0, 0.0, 1e-10, -1e-10, 0.0004])
