"""A scaling model for ``gr1split check --scheduler``: wall time against workers.

The series is the paper's Fig. 5 (a 14x14 grid, wall density 0.3, n goal
pairs; ``scripts/gridworld.py``, seed 1), extended to n = 50 goals. For each
instance the script

1. measures, on this machine, the seconds of every one of the n chain games
   played in-process (``gr1split.check(..., method="decompose", jobs=1)``,
   ``result.games``), the parent's encoding ``E`` (``encode_seconds``) and a
   worker's build ``B`` (parse, encode and detect the goals, as a worker does
   for the first task of a spec);
2. runs the same check through a real ``dask.distributed.LocalCluster`` of
   k = 1 and k = 2 worker processes (one thread each) on loopback, each run
   with the workers' built games forgotten first (a new spec, as in real use),
   and, for reference, through the local fork pool with 2 jobs;
3. fits the two overheads of a cluster run on the k = 1 runs, by least
   squares: a fixed cost per run ``O`` (connecting, the ring the parent plays
   before it hands the games off, collecting) and a cost per task ``c``
   (dispatch, the result's trip back):
   ``wall(1) - E - B - sum(t) = O + n * c``;
4. predicts the wall time for k = 1..64 workers as
   ``O + E + makespan_k``, where ``makespan_k`` list-schedules the games
   (durations ``t + c``) in chain order onto k workers, each free from ``B``
   on (its own build), a game going to the first worker free: what Dask's
   scheduler does with tasks submitted at once. The same with the games
   longest first (LPT) is given too, as what a duration-aware order could get;
5. checks the prediction against the measured runs: k = 1 in-sample (the fit),
   k = 2 out of sample; writes ``scripts/results/scale.md`` (tables) and
   ``scripts/results/scale.png`` (the plot).

All figures are medians over ``--repeat`` runs (the machine is shared and
noisy). The model assumes that a game takes on a remote worker what it takes
here, one core each: past k = 2 it is an extrapolation (this machine has 2
cores), which a real cluster's network latency would shift by about a round
trip per task.

Usage::

    .venv/bin/pip install -e '.[dask]' matplotlib
    .venv/bin/python scripts/scale_model.py                 # about 8 minutes on 2 cores
    .venv/bin/python scripts/scale_model.py --goals 2,10,50 --repeat 1   # a quick look
"""

from __future__ import annotations

import argparse
import gc
import heapq
import logging
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

from gridworld import gridworld, to_yaml  # noqa: E402

import gr1split  # noqa: E402
from gr1split.game.decompose import detect  # noqa: E402
from gr1split.game.encode import encode_spec as encode  # noqa: E402

SIZE, DENSITY, SEED = 14, 0.3, 1
DEFAULT_GOALS = [2, 4, 6, 8, 10, 12, 20, 30, 40, 50]
PREDICTED_K = [1, 2, 4, 8, 16, 32, 64]


def instance(goals: int, seed: int = SEED) -> gr1split.lang.spec.Spec:
    text = to_yaml(gridworld(SIZE, DENSITY, goals, seed))
    return gr1split.parse_spec(text, "yaml", f"grid_{SIZE}x{SIZE}_n{goals}.yaml")


def measure_in_process(spec) -> dict:
    """Per-game seconds (jobs=1), the parent's encoding and a worker's build."""
    result = gr1split.check(spec, method="decompose", jobs=1)
    started = time.perf_counter()
    game = encode(gr1split.parse_spec(spec.text, spec.format, "<build>"))
    detect(game)
    build = time.perf_counter() - started
    del game
    gc.collect()
    return {"games": [g["seconds"] for g in result.games], "encode": result.encode_seconds,
            "build": build, "realizable": result.realizable}


def _forget_games() -> None:
    """On a worker: drop the games it has built, as if every spec were new."""
    from gr1split.run import cluster as remote

    remote._GAMES.clear()
    gc.collect()


def measure_cluster(spec, client, address: str) -> tuple[float, bool, list[float]]:
    """Wall seconds, verdict, and each game's seconds as its worker measured them."""
    client.run(_forget_games)
    started = time.perf_counter()
    result = gr1split.check(spec, method="decompose", scheduler=address)
    wall = time.perf_counter() - started
    return wall, result.realizable, [g["seconds"] for g in result.games]


def measure_pool(spec) -> tuple[float, bool]:
    started = time.perf_counter()
    result = gr1split.check(spec, method="decompose", jobs=2)
    return time.perf_counter() - started, result.realizable


def makespan(durations: list[float], workers: int, ready: float, longest_first: bool) -> float:
    """List scheduling: each game, in order, to the worker free first."""
    order = sorted(durations, reverse=True) if longest_first else durations
    free = [ready] * min(workers, max(1, len(order)))
    heapq.heapify(free)
    for duration in order:
        heapq.heappush(free, heapq.heappop(free) + duration)
    return max(free)


class Model:
    """wall(k) = O + E + makespan_k(t + c, ready at B)."""

    def __init__(self, per_run: float, per_task: float):
        self.per_run = per_run
        self.per_task = per_task

    @classmethod
    def fit(cls, rows: list[dict]) -> Model:
        """Least squares of wall(1) - E - B - sum(t) = O + n c over the rows."""
        xs = [len(r["games"]) for r in rows]
        ys = [r["wall"][1] - r["encode"] - r["build"] - sum(r["games"]) for r in rows]
        mx, my = statistics.fmean(xs), statistics.fmean(ys)
        sxx = sum((x - mx) ** 2 for x in xs)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx else 0.0
        if slope < 0:  # noise: no per-task cost to speak of
            return cls(max(0.0, my), 0.0)
        return cls(max(0.0, my - slope * mx), slope)

    def predict(self, row: dict, workers: int, longest_first: bool = False,
                games: list[float] | None = None) -> float:
        """Predicted wall seconds; ``games``: other per-game seconds than row's."""
        durations = [t + self.per_task for t in (row["games"] if games is None else games)]
        return (self.per_run + row["encode"]
                + makespan(durations, workers, row["build"], longest_first))


def median_games(samples: list[list[float]]) -> list[float]:
    return [statistics.median(column) for column in zip(*samples)]


def run(goals: list[int], repeat: int, log) -> list[dict]:
    from distributed import Client, LocalCluster

    clusters = {}
    clients = {}
    for k in (1, 2):
        clusters[k] = LocalCluster(n_workers=k, threads_per_worker=1, processes=True,
                                   host="127.0.0.1", dashboard_address=None,
                                   silence_logs=logging.ERROR)
        clients[k] = Client(clusters[k].scheduler_address, set_as_default=False)
    try:
        warm = instance(2, seed=99)
        for k in (1, 2):  # the workers' first task imports gr1split and dd
            measure_cluster(warm, clients[k], clusters[k].scheduler_address)
        measure_pool(warm)
        rows = []
        for n in goals:
            spec = instance(n)
            samples, walls, pool = [], {1: [], 2: []}, []
            remote_games: dict[int, list[list[float]]] = {1: [], 2: []}
            loads = []
            verdicts = set()
            for rep in range(repeat):
                local = measure_in_process(spec)
                samples.append(local)
                verdicts.add(local["realizable"])
                for k in (1, 2):
                    wall, verdict, games = measure_cluster(spec, clients[k],
                                                           clusters[k].scheduler_address)
                    walls[k].append(wall)
                    remote_games[k].append(games)
                    verdicts.add(verdict)
                loads.append(os.getloadavg()[0])
                wall, verdict = measure_pool(spec)
                pool.append(wall)
                verdicts.add(verdict)
                log(f"n={n} repeat {rep + 1}: sum of games {sum(local['games']):.2f} s, "
                    f"cluster k=1 {walls[1][-1]:.2f} s, k=2 {walls[2][-1]:.2f} s, "
                    f"pool 2 jobs {pool[-1]:.2f} s")
            if len(verdicts) != 1:
                raise SystemExit(f"n={n}: the verdicts disagree: {verdicts}")
            rows.append({
                "n": n,
                "games": median_games([s["games"] for s in samples]),
                "encode": statistics.median(s["encode"] for s in samples),
                "build": statistics.median(s["build"] for s in samples),
                "wall": {k: statistics.median(v) for k, v in walls.items()},
                "pool": statistics.median(pool),
                "remote_games": {k: median_games(v) for k, v in remote_games.items()},
                "load": statistics.median(loads),
                "realizable": verdicts.pop(),
            })
        return rows
    finally:
        for k in clients:
            clients[k].close()
            clusters[k].close()


def _error(predicted: float, measured: float) -> str:
    return f"{100 * (predicted - measured) / measured:+.0f}%"


def report(rows: list[dict], model: Model, args, seconds: float) -> str:
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    lines = [
        "# Scaling model: `gr1split check --scheduler` against the number of workers",
        "",
        f"{time.strftime('%Y-%m-%d %H:%M')}, {os.cpu_count()} cores, gr1split "
        f"{gr1split.__version__}, Python {platform.python_version()}; {seconds:.0f} s in all, "
        f"load average at the end {load}. Command: "
        f"`{' '.join(['scripts/scale_model.py', *sys.argv[1:]])}`.",
        "",
        f"Series: the paper's Fig. 5 extended to 50 goals: {SIZE}x{SIZE} grid, wall "
        f"density {DENSITY}, seed {SEED}, n goals (n chain games; every instance is "
        "realizable, so the blocking game is never played). Medians of "
        f"{args.repeat} runs. Measured walls are whole `gr1split.check` calls (encoding "
        "included, interpreter start not) on a `LocalCluster` of k worker processes "
        "on this machine, each run with the workers' built games forgotten first.",
        "",
        f"Fitted on the k = 1 runs: **O = {model.per_run:.3f} s per run, "
        f"c = {1000 * model.per_task:.1f} ms per task**. Prediction: "
        "`O + E + makespan_k`, games in chain order onto the first free worker, each "
        "worker starting after its own build B.",
        "",
        "## Measured and predicted, k = 1 and 2",
        "",
        "| n | sum of games s | longest s | E s | B s | k=1 measured | k=1 predicted | "
        "error | k=2 measured | k=2 predicted | error | local pool, 2 jobs |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        p1, p2 = model.predict(r, 1), model.predict(r, 2)
        lines.append(
            f"| {r['n']} | {sum(r['games']):.2f} | {max(r['games']):.2f} | {r['encode']:.3f} "
            f"| {r['build']:.3f} | {r['wall'][1]:.2f} | {p1:.2f} | {_error(p1, r['wall'][1])} "
            f"| {r['wall'][2]:.2f} | {p2:.2f} | {_error(p2, r['wall'][2])} "
            f"| {r['pool']:.2f} |"
        )
    lines += [
        "",
        "Where the k = 2 error comes from: the games' own seconds as the workers "
        "measured them (sum over the games) against the in-process sum that the "
        "model takes, and the model's k = 2 wall recomputed from the k = 2 run's own "
        "game seconds (so only the scheduling and the overheads are modelled). "
        "Load: the 1-minute load average during the point (2 cores).",
        "",
        "| n | in-process sum s | workers' sum, k=1 | workers' sum, k=2 | k=2 measured "
        "| k=2 from its own game times | error | load |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        own = model.predict(r, 2, games=r["remote_games"][2])
        lines.append(
            f"| {r['n']} | {sum(r['games']):.2f} | {sum(r['remote_games'][1]):.2f} "
            f"| {sum(r['remote_games'][2]):.2f} | {r['wall'][2]:.2f} | {own:.2f} "
            f"| {_error(own, r['wall'][2])} | {r['load']:.2f} |"
        )
    errors1 = [abs(model.predict(r, 1) - r["wall"][1]) / r["wall"][1] for r in rows]
    errors2 = [abs(model.predict(r, 2) - r["wall"][2]) / r["wall"][2] for r in rows]
    lines += [
        "",
        f"Median absolute error: k = 1 (in-sample) {100 * statistics.median(errors1):.0f}%, "
        f"k = 2 (out of sample) {100 * statistics.median(errors2):.0f}%; "
        f"worst k = 2 {100 * max(errors2):.0f}%.",
        "",
        "## Predicted wall seconds for k workers",
        "",
        "In chain order (what the cluster does); in brackets with the games longest "
        "first (LPT). Past k = n every game has its own worker: the wall is then "
        "O + E + B + c + the longest game.",
        "",
        "| n | " + " | ".join(f"k={k}" for k in PREDICTED_K) + " | speed-up k=64 / k=1 |",
        "|---|" + "---|" * (len(PREDICTED_K) + 1),
    ]
    for r in rows:
        cells = []
        for k in PREDICTED_K:
            ordered, lpt = model.predict(r, k), model.predict(r, k, longest_first=True)
            cells.append(f"{ordered:.2f}" + (f" ({lpt:.2f})" if abs(lpt - ordered) >= 0.005
                                             else ""))
        speedup = model.predict(r, 1) / model.predict(r, 64)
        lines.append(f"| {r['n']} | " + " | ".join(cells) + f" | {speedup:.1f}x |")
    lines += ["", "![wall time against workers](scale.png)", ""]
    return "\n".join(lines)


def plot(rows: list[dict], model: Model, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ks = list(range(1, 65))
    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.8))
    shown = [r for r in rows if r["n"] in (6, 10, 20, 30, 50)] or rows
    for r in shown:
        line, = left.plot(ks, [model.predict(r, k) for k in ks], label=f"n = {r['n']}")
        left.plot(ks, [model.predict(r, k, longest_first=True) for k in ks], ls=":",
                  color=line.get_color())
        left.plot([1, 2], [r["wall"][1], r["wall"][2]], "o", color=line.get_color())
    left.set_xscale("log", base=2)
    left.set_yscale("log")
    left.set_xlabel("Dask workers k")
    left.set_ylabel("wall seconds (one check)")
    left.set_title("predicted (lines; dotted: LPT order), measured (dots)")
    left.legend()
    left.grid(True, which="both", alpha=0.3)
    ns = [r["n"] for r in rows]
    for k in (1, 2, 4, 16, 64):
        line, = right.plot(ns, [model.predict(r, k) for r in rows], label=f"k = {k}")
        if k in (1, 2):
            right.plot(ns, [r["wall"][k] for r in rows], "o", color=line.get_color())
    right.plot(ns, [r["pool"] for r in rows], "x", color="black", label="local pool, 2 jobs")
    right.set_yscale("log")
    right.set_xlabel("goals n (14x14 grid, density 0.3)")
    right.set_ylabel("wall seconds")
    right.set_title("against n: predicted (lines), measured (markers)")
    right.legend()
    right.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--goals", default=",".join(map(str, DEFAULT_GOALS)),
                        help="comma-separated goal counts n (default: %(default)s)")
    parser.add_argument("--repeat", type=int, default=3, help="runs per point (median)")
    parser.add_argument("--output", default=str(ROOT / "scripts" / "results"),
                        help="folder for scale.md and scale.png")
    args = parser.parse_args(argv)
    goals = [int(x) for x in args.goals.split(",")]
    started = time.perf_counter()
    rows = run(goals, args.repeat, lambda text: print(text, flush=True))
    model = Model.fit(rows)
    folder = Path(args.output)
    folder.mkdir(parents=True, exist_ok=True)
    text = report(rows, model, args, time.perf_counter() - started)
    (folder / "scale.md").write_text(text)
    plot(rows, model, folder / "scale.png")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
