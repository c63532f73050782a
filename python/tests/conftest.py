"""Fixtures of the `tandem` package's tests: the `tandem` binary the
package is compared with (TANDEM_BIN, required), a server on a free
loopback port, a trial it recorded, random run specs."""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any, Dict, Iterator, List, Optional, Tuple

import pytest

TOKEN = "pytest-token-0123"


@pytest.fixture(scope="session")
def tandem_bin() -> Path:
    """The `tandem` binary built from this checkout (`cargo build`, then
    TANDEM_BIN=target/debug/tandem). A missing one fails the tests that
    need it, loudly: they are the point of the suite."""
    value = os.environ.get("TANDEM_BIN")
    if not value:
        pytest.fail(
            "TANDEM_BIN is not set: build the CLI (cargo build) and run "
            "TANDEM_BIN=target/debug/tandem pytest python/tests",
            pytrace=False,
        )
    path = Path(value).resolve()
    if not os.access(path, os.X_OK):
        pytest.fail(f"TANDEM_BIN={value}: not an executable file", pytrace=False)
    return path


def random_spec(rng: random.Random) -> Dict[str, Any]:
    """One run with every switch and some overrides drawn: tandem.sim's
    keywords (the scenario fields flat)."""
    spec: Dict[str, Any] = {"scenario": rng.choice(["translate", "arc"])}
    if rng.random() < 0.7:
        spec["params"] = {
            "k1": rng.uniform(2.0, 30.0),
            "k2": rng.uniform(0.2, 3.0),
            "f0": rng.uniform(10.0, 40.0),
            "zeta_high": rng.uniform(1.0, 2.0),
        }
    if rng.random() < 0.6:
        spec["bap"] = rng.random() < 0.5
    if rng.random() < 0.6:
        spec["damping_mode"] = rng.choice(["variable", "low", "high"])
    if rng.random() < 0.6:
        spec["sensor_hz"] = rng.choice([10.0, 50.0, 500.0, rng.uniform(5.0, 200.0)])
    spec["duration_s"] = rng.choice([1.0, 2.5, rng.uniform(0.5, 6.0)])
    for key, lo, hi in (
        ("lever_m", 0.4, 0.9),
        ("person_stiffness_n_per_m", 20.0, 300.0),
        ("move_time_s", 1.0, 4.0),
        ("start_delay_s", 0.0, 1.0),
        ("robot_lag_s", 0.0, 0.3),
    ):
        if rng.random() < 0.4:
            spec[key] = rng.uniform(lo, hi)
    return spec


SIM_KEYS = ("params", "bap", "damping_mode", "sensor_hz", "duration_s")


def cli_sim(tandem_bin: Path, spec: Dict[str, Any], workdir: Path) -> Tuple[Any, Path]:
    """`tandem sim` for a spec of tandem.sim's keywords: (metrics as
    json.loads reads its stdout, the log CSV it wrote)."""
    args = [str(tandem_bin), "sim", "--scenario", spec["scenario"]]
    overrides = {k: v for k, v in spec.items() if k != "scenario" and k not in SIM_KEYS}
    if overrides:
        path = workdir / "scenario.json"
        path.write_text(json.dumps(overrides))
        args += ["--scenario-file", str(path)]
    if "params" in spec:
        path = workdir / "params.json"
        path.write_text(json.dumps(spec["params"]))
        args += ["--params", str(path)]
    if "bap" in spec:
        args += ["--bap", "on" if spec["bap"] else "off"]
    if "damping_mode" in spec:
        args += ["--damping", spec["damping_mode"]]
    if "sensor_hz" in spec:
        args += ["--sensor-hz", repr(spec["sensor_hz"])]
    if "duration_s" in spec:
        args += ["--duration", repr(spec["duration_s"])]
    csv_path = workdir / "run.csv"
    args += ["--output", str(csv_path)]
    out = subprocess.run(args, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout), csv_path


def same_bits(a: Any, b: Any, where: str = "") -> None:
    """a and b equal as JSON values, every float by its bits (and int
    stays int, float stays float)."""
    assert type(a) is type(b), f"{where}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        assert list(a) == list(b), f"{where}: keys {list(a)} vs {list(b)}"
        for k in a:
            same_bits(a[k], b[k], f"{where}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            same_bits(x, y, f"{where}[{i}]")
    elif isinstance(a, float):
        assert a.hex() == b.hex() or (math.isnan(a) and math.isnan(b)), f"{where}: {a!r} vs {b!r}"
    else:
        assert a == b, f"{where}: {a!r} vs {b!r}"


class Server:
    """`tandem serve` on the simulator, on a free loopback port."""

    def __init__(self, tandem_bin: Path, workdir: Path) -> None:
        self.recordings = workdir / "recordings"
        self.proc = subprocess.Popen(
            [
                str(tandem_bin),
                "serve",
                "--listen",
                "127.0.0.1:0",
                "--token",
                TOKEN,
                "--recordings",
                str(self.recordings),
            ],
            cwd=workdir,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            text=True,
        )
        assert self.proc.stdout is not None
        line = self.proc.stdout.readline()
        assert "http://" in line, f"tandem serve printed {line!r}"
        self.base = line.split("http://", 1)[1].split("/", 1)[0]

    def api(self, method: str, path: str, body: Optional[Any] = None) -> Tuple[int, Any]:
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(
            f"http://{self.base}{path}",
            data=data,
            method=method,
            headers={"Authorization": f"Bearer {TOKEN}", "Content-Type": "application/json"},
        )
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                return r.status, json.loads(r.read() or b"null")
        except urllib.error.HTTPError as e:
            return e.code, json.loads(e.read() or b"null")

    def stop(self) -> None:
        self.proc.terminate()
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


@pytest.fixture(scope="session")
def server(tandem_bin: Path, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Server]:
    s = Server(tandem_bin, tmp_path_factory.mktemp("server"))
    try:
        yield s
    finally:
        s.stop()


@pytest.fixture(scope="session")
def recorded_trial(server: Server) -> Path:
    """A live trial the server recorded: start, half a second of the loop,
    stop; `DIR/NAME` once its trial file says complete."""
    status, body = server.api(
        "PUT", "/api/trial", {"subject": "S01", "condition": "pytest", "notes": "a, b"}
    )
    assert status == 200, body
    assert server.api("POST", "/api/control/start", {})[0] == 200
    time.sleep(0.5)
    assert server.api("POST", "/api/control/stop", {})[0] == 200
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        files: List[Path] = sorted(server.recordings.glob("*.trial.json"))
        if files and json.loads(files[-1].read_text()).get("complete"):
            return files[-1].with_name(files[-1].name[: -len(".trial.json")])
        time.sleep(0.1)
    raise AssertionError("the trial did not complete")
