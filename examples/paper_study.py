#!/usr/bin/env python3
"""The paper's translation study (§V, Fig. 9) through Tandem's REST API.

Three damping modes (ζ fixed low, fixed high, and the power-based variable
law, with ζ ∈ [0.4, 1.5] as in the paper and BAP on), each repeated with
variations of the simulated person (arm stiffness, how fast they move, how
far). Prints a table of energies and settle times and saves each run's log
CSV. Standard library only.

    tandem serve --token secret &
    python3 examples/paper_study.py --server http://127.0.0.1:8080 --token secret --out study/
"""
import argparse
import json
import os
import statistics
import sys
import time
import urllib.error
import urllib.request

MODES = ["low", "high", "variable"]
# Person variations: (stiffness N/m, move time s, distance m).
PEOPLE = [(150.0, 4.0, 1.0), (120.0, 4.0, 1.0), (180.0, 4.5, 1.2), (150.0, 3.5, 0.8)]


def request(method, url, token, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(url, data=data, method=method)
    req.add_header("Authorization", "Bearer " + token)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=30) as resp:
            return resp.status, resp.read()
    except urllib.error.HTTPError as e:
        sys.exit(f"{method} {url}: HTTP {e.code}: {e.read().decode(errors='replace')}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--server", default="http://127.0.0.1:8080")
    ap.add_argument("--token", default=os.environ.get("TANDEM_TOKEN", ""))
    ap.add_argument("--out", default="paper_study")
    ap.add_argument("--duration", type=float, default=12.0, help="seconds per run")
    args = ap.parse_args()
    api = args.server.rstrip("/") + "/api"

    runs, labels = [], []
    for mode in MODES:
        for k, (stiffness, move_time, distance) in enumerate(PEOPLE):
            runs.append({
                "scenario": "translate",
                "scenario_overrides": {
                    "person_stiffness_n_per_m": stiffness,
                    "move_time_s": move_time,
                    "distance_m": distance,
                },
                "params": {"zeta_low": 0.4, "zeta_high": 1.5},
                "bap": True,
                "damping_mode": mode,
                "duration_s": args.duration,
            })
            labels.append((mode, k))

    status, body = request("POST", api + "/experiments", args.token, {"runs": runs})
    exp_id = json.loads(body)["id"]
    print(f"experiment {exp_id}: {len(runs)} runs submitted", file=sys.stderr)
    while True:
        _, body = request("GET", f"{api}/experiments/{exp_id}", args.token)
        state = json.loads(body)
        if state["status"] != "running":
            break
        print(f"  {state['done']}/{state['total']} done", file=sys.stderr)
        time.sleep(0.5)
    if state["status"] != "done":
        sys.exit(f"experiment ended {state['status']}")

    os.makedirs(args.out, exist_ok=True)
    by_mode = {m: [] for m in MODES}
    print(f"{'mode':<9} {'person':>6} {'energy J':>9} {'settle s':>9} {'overshoot m':>12} {'detached':>8}")
    for result in sorted(state["results"], key=lambda r: r["run"]):
        k = result["run"]
        mode, person = labels[k]
        m = result["metrics"]
        by_mode[mode].append(m)
        settle = "-" if m["settle_time_s"] is None else f"{m['settle_time_s']:.2f}"
        print(f"{mode:<9} {person:>6} {m['energy_j']:>9.2f} {settle:>9} {m['overshoot_m']:>12.3f} {str(m['detached']):>8}")
        _, csv = request("GET", f"{api}/experiments/{exp_id}/runs/{k}.csv", args.token)
        with open(os.path.join(args.out, f"run{k:03d}_{mode}_person{person}.csv"), "wb") as fh:
            fh.write(csv)

    mean_e = {m: statistics.mean(x["energy_j"] for x in by_mode[m]) for m in MODES}
    print()
    for m in MODES:
        print(f"mean energy {m:<9} {mean_e[m]:8.2f} J")
    if mean_e["variable"] > 0:
        print(f"energy ratio high/variable: {mean_e['high'] / mean_e['variable']:.2f} (paper: 2.6)")
    print(f"CSV logs in {args.out}/", file=sys.stderr)


if __name__ == "__main__":
    main()
