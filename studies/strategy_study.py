#!/usr/bin/env python3
"""The strategy study: cells of learner settings (the strategy preset with some flags changed),
each trained by the single-process learner (`tennis-learner local`, one core) for several seeds,
two runs at a time; every checkpoint of every run is scored by `study_kit.sweep` (exact
regret per decision at skill 0.90 and the exact match-win of the greedy choices) against the
transitions taken and the wall time. Each run's rows go to docs/results/strategy/2026-12-15-study/CELL-seedS.json
as it finishes (a run already there is skipped, so the study resumes); its run directory
under runs/study/ keeps the checkpoints' networks, not their training state. `--summary` prints the tables of docs/results/journal/strategy.md from those files.

    studies/strategy_study.sh [--cells A,B] [--seeds 1,2,3] [--jobs 2]   (builds, then runs this)
    studies/strategy_study.sh --summary
"""
import argparse
import concurrent.futures
import json
import pathlib
import shutil
import statistics
import subprocess

from study_kit import checkpoints, sweep, t_interval

LEARNER = "target/release/tennis-learner"
OUT = pathlib.Path("docs/results/strategy/2026-12-15-study")
RUNS = pathlib.Path("runs/study")
GRID_MATCHES = "2000"  # about 1.3 M transitions: the budget every grid cell takes
ABLATION_MATCHES = "2000"  # about 1.3 M transitions, a third of the preset's, as the grid

# name -> (what it is, learner flags on top of `--preset strategy`), in the order they run: the
# cheap grid cells first, the ablations, the batch's size, then the grid's costliest ratio (0.125, over the
# 0.5 M buffer only: the preset before; its 5 M cell is left out for time).
CELLS = {}
GRID = [(ratio, capacity, label) for ratio in ["0.05", "0.02", "0.01", "0.005", "0.125"]
        for capacity, label in [("500000", "0.5M"), ("5000000", "5M")]][:-1]


def add_grid_cells(cells: list[tuple[str, str, str]]) -> None:
    for ratio, capacity, label in cells:
        CELLS[f"grid-r{ratio}-c{label}"] = (
            f"{ratio} updates per transition, buffer {label}, {GRID_MATCHES} matches",
            ["--updates-per-transition", ratio, "--replay-capacity", capacity,
             "--matches", GRID_MATCHES])


add_grid_cells(GRID[:-1])
# Each lever of the recipe removed in turn; the recipe itself at this budget is the grid's
# 0.02 over 5 M cell.
ABLATIONS = {
    "paper-lr": ("the paper's learning rate, 5e-4", ["--lr", "5e-4"]),
    "no-advantage-learning": ("advantage learning off", ["--advantage-learning", "0"]),
    "match-horizon": ("bootstrapping across points (horizon match)", ["--horizon", "match"]),
    "lr-decay": ("a learning rate falling from 2e-5 to 2e-6", ["--lr-last", "2e-6"]),
}
for name, (what, flags) in ABLATIONS.items():
    CELLS[f"ablation-{name}"] = (f"{what}, {ABLATION_MATCHES} matches",
                                 [*flags, "--matches", ABLATION_MATCHES])
# The batch's size at the recipe's samples per transition (0.02 x 512 = 10.24: the grid's 0.02
# over 5 M cell), so at about its compute: more, smaller steps.
for batch, ratio in [("128", "0.08"), ("256", "0.04")]:
    CELLS[f"batch-b{batch}-r{ratio}"] = (
        f"batch {batch} at {ratio} updates per transition (10.24 samples per transition), "
        f"buffer 5M, {GRID_MATCHES} matches",
        ["--batch-size", batch, "--updates-per-transition", ratio,
         "--replay-capacity", "5000000", "--matches", GRID_MATCHES])
# The paper's own settings (its preset), at its replay ratio and at a low one.
CELLS["paper-r1"] = ("the paper's preset (one update per transition, batch 128)", [])
CELLS["paper-r0.02"] = ("the paper's preset at 0.02 updates per transition",
                        ["--updates-per-transition", "0.02"])
add_grid_cells(GRID[-1:])  # 0.125 over 0.5 M: the preset before (last: the costliest)


# The strategy preset as the study was made: before its point inputs, falling learning rate and
# playing average (docs/results/journal/strategy.md).
STRATEGY_BEFORE = ["--preset", "strategy", "--inputs", "raw", "--lr-last", "none",
                   "--average-over", "none"]


def flags_of(cell: str) -> list[str]:
    preset = ["--preset", "paper"] if cell.startswith("paper-") else STRATEGY_BEFORE
    return [*preset, *CELLS[cell][1]]


def result_path(cell: str, seed: int) -> pathlib.Path:
    return OUT / f"{cell}-seed{seed}.json"


def train_and_score(cell: str, seed: int) -> str:
    run = RUNS / f"{cell}-seed{seed}"
    shutil.rmtree(run, ignore_errors=True)
    log = RUNS / f"{cell}-seed{seed}.log"
    with log.open("w") as out:
        subprocess.run([LEARNER, "local", *flags_of(cell), "--seed", str(seed),
                        "--checkpoint-every", "250", "--runs-dir", str(RUNS),
                        "--run-id", run.name], check=True, stdout=out, stderr=out)
    rows = []
    for checkpoint in checkpoints(run):
        sidecar = json.loads((checkpoint / "checkpoint.json").read_text())
        result = sweep(checkpoint)
        exact = result["policy_exact"]
        match_win = next(r["match_win"] for r in exact["readings"] if r["fatigue"] == 1.0)
        rows.append({"matches": sidecar["matches"], "transitions": sidecar["global_steps"],
                     "updates": sidecar["updates"], "wall_seconds": sidecar["wall_seconds"],
                     "regret_pp": 100 * result["regret"]["all"]["regret"],
                     "exact_match_win": 100 * match_win,
                     "gap_pp": 100 * (exact["optimum_match_win"] - match_win)})
    record = {"cell": cell, "seed": seed, "flags": flags_of(cell), "checkpoints": rows}
    result_path(cell, seed).write_text(json.dumps(record, indent=1) + "\n")
    for state in run.glob("checkpoints/*/optimizer.safetensors*"):
        state.unlink()  # the replay buffer; the networks stay for studies/value_gaps.py
    return f"{cell} seed {seed}: final regret {rows[-1]['regret_pp']:.4f} pp, gap {rows[-1]['gap_pp']:.2f}"


def interval(values: list[float]) -> str:
    """Mean and the half-width of a 95% Student-t interval, as text."""
    mean, half = t_interval(values)
    return f"{mean:.3f} ± {half:.3f}" if len(values) > 1 else f"{mean:.3f}"


def at(rows: list[dict], key: str, limit: float) -> dict | None:
    """The last checkpoint with `key` at most `limit`."""
    before = [r for r in rows if r[key] <= limit]
    return before[-1] if before else None


def budget_table(records: dict[str, list[dict]], key: str, limits: list[float], unit: str,
                 scale: float) -> None:
    """Mean regret and gap over seeds at each budget (`limit * scale` of `key`); where a run
    ended before nine tenths of it, the final values marked "(over)"; "-" before any checkpoint."""
    print("\n| cell | " + " | ".join(f"regret pp / gap pp at {limit:g} {unit}" for limit in limits)
          + " |")
    print("|---|" + "---|" * len(limits))
    for cell, runs in records.items():
        cells = []
        for limit in limits:
            reached = [at(r["checkpoints"], key, limit * scale) for r in runs]
            ended_early = any(r["checkpoints"][-1][key] < 0.9 * limit * scale for r in runs)
            if None in reached:
                cells.append("-")
            else:
                cells.append(f"{statistics.mean(x['regret_pp'] for x in reached):.3f} / "
                             f"{statistics.mean(x['gap_pp'] for x in reached):.2f}"
                             + (" (over)" if ended_early else ""))
        print(f"| {cell} | " + " | ".join(cells) + " |")


def summary() -> None:
    records: dict[str, list[dict]] = {}
    for path in sorted(OUT.glob("*.json")):
        record = json.loads(path.read_text())
        records.setdefault(record["cell"], []).append(record)
    print("| cell | seeds | final regret pp (0.90) | final gap pp | best regret in the last 5 checkpoints | "
          "M transitions | training s | seeds below 0.02 / 0.01 pp at the end |")
    print("|---|---|---|---|---|---|---|---|")
    records = {cell: records[cell] for cell in CELLS if cell in records}
    for cell, runs in records.items():
        finals = [r["checkpoints"][-1] for r in runs]
        regrets = [f["regret_pp"] for f in finals]
        print(f"| {cell} | {len(runs)} | {interval(regrets)} | "
              f"{interval([f['gap_pp'] for f in finals])} | "
              f"{interval([min(c['regret_pp'] for c in r['checkpoints'][-5:]) for r in runs])} | "
              f"{statistics.mean(f['transitions'] for f in finals) / 1e6:.2f} | "
              f"{statistics.mean(f['wall_seconds'] for f in finals):.0f} | "
              f"{sum(x < 0.02 for x in regrets)} / {sum(x < 0.01 for x in regrets)} |")
    grid = {c: r for c, r in records.items() if c.startswith("grid-")}
    print("\nAt a fixed budget of transitions (the last checkpoint within it; the mean over seeds):")
    budget_table(grid, "transitions", [0.5, 1.0, 1.3], "M transitions", 1e6)
    print("\nAt a fixed wall time (the last checkpoint within it; the mean over seeds):")
    budget_table(grid, "wall_seconds", [30, 60, 120, 240], "s", 1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", help="comma-separated cell names (default: all)")
    parser.add_argument("--seeds", default="1,2,3")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--summary", action="store_true")
    args = parser.parse_args()
    if args.summary:
        summary()
        return
    known = list(CELLS)
    cells = args.cells.split(",") if args.cells else known
    unknown = [c for c in cells if c not in known]
    if unknown:
        parser.error(f"unknown cells {unknown}; known: {', '.join(known)}")
    OUT.mkdir(parents=True, exist_ok=True)
    RUNS.mkdir(parents=True, exist_ok=True)
    todo = [(c, int(s)) for c in cells for s in args.seeds.split(",")
            if not result_path(c, int(s)).exists()]
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        for line in pool.map(lambda job: train_and_score(*job), todo):
            print(line, flush=True)


if __name__ == "__main__":
    main()
