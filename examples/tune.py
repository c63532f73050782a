#!/usr/bin/env python3
"""Tunes the barrier and damping gains over a population of people.

The paper's gains were tuned by hand for one person. This searches f0, β,
κ, k1, k2, ζ_low, ζ_high, λ and τ_v,max with Optuna's multi-objective TPE
over three objectives measured on a *training* population: the detachment
rate, the mean energy the person puts in (E, the human effort of paper
§V) and the mean peak hand force. The paper's gains are the first trial,
so the front is always compared with them. The gains kept are the trial
of least mean energy among those with zero training detachments; they and
the paper's are then run on a *held-out* population (another seed) at
each sensor rate, and the Pareto front (detachment rate against energy,
coloured by peak force) is written with matplotlib when it is installed.

Every population is `tandem.population` (local threads) or, with `--ray`
or `--address`, `tandem.cluster.population` (Ray tasks over chunks of
people): the same tables bit for bit, so the same study.

    python examples/tune.py --trials 200 --n 400 --test-n 1000 --output out/
    python examples/tune.py --trials 3 --n 8 --ray --num-cpus 2   # smoke

See docs/tuning.md.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence

import optuna

import tandem

#: The population: the arc (the experiment where the object tears off),
#: people who differ in arm stiffness and damping, lever, pace and angle,
#: on robots of different lag. The sensor rate is set per run of the study.
POPULATION: Dict[str, Any] = {
    "scenario": "arc",
    "seed": 0,
    "draws": {
        "person_stiffness_n_per_m": {"log_uniform": {"lo": 10, "hi": 60}},
        "person_damping_ns_per_m": {"normal": {"mean": 6, "sd": 2, "lo": 1}},
        "lever_m": {"uniform": {"lo": 0.45, "hi": 0.8}},
        "move_time_s": {"uniform": {"lo": 2, "hi": 4}},
        "angle_deg": {"uniform": {"lo": 60, "hi": 120}},
        "robot_lag_s": {"uniform": {"lo": 0.05, "hi": 0.2}},
    },
}

#: The searched gains: (name, low, high, log scale). ζ_low's range ends
#: where ζ_high's begins, so every trial is valid (ζ_low ≤ ζ_high).
SPACE = [
    ("f0", 5.0, 60.0, False),
    ("beta", 0.01, 0.1, False),
    ("kappa", 5.0, 200.0, True),
    ("k1", 1.0, 100.0, True),
    ("k2", 0.1, 10.0, True),
    ("zeta_low", 0.05, 0.5, True),
    ("zeta_high", 0.5, 5.0, True),
    ("lambda", 0.3, 30.0, True),
    ("tau_v_max", 5.0, 40.0, False),
]

Evaluate = Callable[[Dict[str, Any], Dict[str, Any], int], Dict[str, Any]]


def population_spec(seed: int, rates: Sequence[float]) -> Dict[str, Any]:
    """The population with `seed`, drawing the sensor rate among `rates`."""
    draws = dict(POPULATION["draws"])
    draws["sensor_hz"] = {"choice": [float(r) for r in rates]}
    return {**POPULATION, "seed": seed, "draws": draws}


def evaluator(args: argparse.Namespace) -> Evaluate:
    """params, spec, n -> the population's summary, locally or on Ray."""
    if args.ray or args.address:
        from tandem import cluster

        cluster.init(args.address, args.num_cpus)

        def on_ray(params, spec, n):
            return cluster.population(spec, n, params=params, bap=True).attrs["summary"]

        return on_ray

    def local(params, spec, n):
        return tandem.population(spec, n, params=params, bap=True, workers=args.workers).attrs[
            "summary"
        ]

    return local


def objectives(summary: Dict[str, Any]) -> List[float]:
    return [
        summary["detachment_rate"],
        summary["energy_j"]["mean"],
        summary["peak_force_n"]["mean"],
    ]


def pareto_front(study: optuna.Study) -> List[Dict[str, Any]]:
    return [
        {"trial": t.number, "params": t.params, "summary": t.user_attrs["summary"]}
        for t in sorted(study.best_trials, key=lambda t: t.values[1])
    ]


def chosen(study: optuna.Study) -> optuna.trial.FrozenTrial:
    """The least mean energy among the trials with no training detachment
    (else the fewest detachments, then the least energy)."""
    done = [t for t in study.trials if t.values is not None]
    return min(done, key=lambda t: (t.values[0] > 0, t.values[0], t.values[1]))


def plot(path: Path, report: Dict[str, Any]) -> bool:
    """The trials of `report` (detachment rate against mean energy, coloured
    by mean peak force), the Pareto front outlined; False without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    done = [t for t in report["trials"] if t["values"] is not None]
    front = {t["trial"] for t in report["pareto_front"]}
    fig, ax = plt.subplots(figsize=(7, 4.5))
    pts = ax.scatter(
        [100 * t["values"][0] for t in done],
        [t["values"][1] for t in done],
        c=[t["values"][2] for t in done],
        s=[36 if t["trial"] in front else 10 for t in done],
        cmap="viridis",
        edgecolors=["k" if t["trial"] in front else "none" for t in done],
    )
    fig.colorbar(pts, label="mean peak hand force (N)")
    paper = report["trials"][0]["values"]
    ax.scatter([100 * paper[0]], [paper[1]], marker="x", c="red", s=80, label="paper's gains")
    tuned = report["trials"][report["tuned"]["trial"]]["values"]
    label = "tuned: 0 detachments, least energy" if tuned[0] == 0 else (
        "tuned: fewest detachments (none reached 0)")
    ax.scatter([100 * tuned[0]], [tuned[1]], marker="*", c="orange", s=160, edgecolors="k",
               label=label)
    ax.set_xlabel("detachment rate, training population (%)")
    ax.set_ylabel("mean energy E (J)")
    ax.set_title(f"Gain search, {len(done)} trials on {report['args']['n']} people; "
                 "Pareto front outlined", fontsize=10)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return True


def main(argv: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trials", type=int, default=200, help="Optuna trials (the budget)")
    p.add_argument("--n", type=int, default=400, help="people in the training population")
    p.add_argument("--test-n", type=int, help="people in the held-out one (default: --n)")
    p.add_argument("--train-seed", type=int, default=1)
    p.add_argument("--test-seed", type=int, default=2)
    p.add_argument("--search-seed", type=int, default=0, help="the sampler's seed")
    p.add_argument("--sensor-hz", type=float, nargs="+", default=[10.0, 500.0],
                   help="sensor rates: drawn among in training, each held out apart")
    p.add_argument("--workers", type=int, help="local threads (default: one per core)")
    p.add_argument("--ray", action="store_true", help="evaluate on a local Ray")
    p.add_argument("--address", help="evaluate on the Ray cluster at ADDRESS")
    p.add_argument("--num-cpus", type=int, help="CPUs of the local Ray")
    p.add_argument("--output", type=Path, help="write tuning.json (and pareto.png) here")
    args = p.parse_args(argv)
    test_n = args.test_n or args.n
    started = time.perf_counter()
    evaluate = evaluator(args)
    train = population_spec(args.train_seed, args.sensor_hz)
    paper = {name: tandem.default_params()[name] for name, *_ in SPACE}

    def objective(trial: optuna.Trial) -> List[float]:
        params = {name: trial.suggest_float(name, lo, hi, log=log) for name, lo, hi, log in SPACE}
        summary = evaluate(params, train, args.n)
        trial.set_user_attr("summary", summary)
        return objectives(summary)

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        directions=["minimize"] * 3,
        sampler=optuna.samplers.TPESampler(seed=args.search_seed, multivariate=True),
    )
    study.enqueue_trial(paper)
    study.optimize(objective, n_trials=args.trials)
    search_s = time.perf_counter() - started
    best = chosen(study)

    held_out = {}
    for hz in args.sensor_hz:
        test = population_spec(args.test_seed, [hz])
        held_out[f"{hz:g}"] = {
            "paper": evaluate(paper, test, test_n),
            "tuned": evaluate(best.params, test, test_n),
        }
    report = {
        "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()},
        "population": POPULATION,
        "space": [{"name": n, "lo": lo, "hi": hi, "log": log} for n, lo, hi, log in SPACE],
        "paper": {"params": paper, "train": study.trials[0].user_attrs["summary"]},
        "tuned": {"trial": best.number, "params": best.params, "train": best.user_attrs["summary"]},
        "held_out": held_out,
        "pareto_front": pareto_front(study),
        "trials": [
            {"trial": t.number, "params": t.params, "values": t.values} for t in study.trials
        ],
        "wall_s": {"search": search_s, "total": time.perf_counter() - started},
        "cpus": os.cpu_count(),
    }
    if args.output:
        args.output.mkdir(parents=True, exist_ok=True)
        (args.output / "tuning.json").write_text(json.dumps(report, indent=1))
        report["plot"] = plot(args.output / "pareto.png", report)
    for hz, r in held_out.items():
        for who in ("paper", "tuned"):
            s = r[who]
            lo, hi = s["detachment_ci95"]
            print(f"{hz:>5} Hz {who:5}: detached {s['detached']}/{s['n']} "
                  f"({100 * s['detachment_rate']:.1f} %, 95 % CI {100 * lo:.1f}-{100 * hi:.1f}), "
                  f"E {s['energy_j']['mean']:.3f} J (sd {s['energy_j']['sd']:.3f}), "
                  f"peak force {s['peak_force_n']['mean']:.3f} N")
    print(f"tuned gains (trial {best.number}): {json.dumps(best.params)}")
    print(f"wall time: {report['wall_s']['total']:.1f} s ({args.trials} trials)")
    return report


if __name__ == "__main__":
    main()
    sys.exit(0)
