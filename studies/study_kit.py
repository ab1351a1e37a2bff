"""What the study scripts share: the evaluator they ask, a run's checkpoints in order, a checkpoint swept at 0.90, the point
targets a sweep is scored by, and the intervals their tables give (a mean's Student-t, a rate's
Wilson). Standard library only; the scripts run from the repository root after `source
launch/env.sh`."""
import json
import math
import pathlib
import statistics
import subprocess
import tempfile

EVALUATOR = "target/release/tennis-evaluator"
NAN = float("nan")


def checkpoints(run: pathlib.Path) -> list[pathlib.Path]:
    """A run's checkpoints, the fewest matches first by number (the names are padded to five
    digits only: `match-99750` before `match-130000`)."""
    found = (run / "checkpoints").glob("match-*")
    return sorted(found, key=lambda checkpoint: int(checkpoint.name.removeprefix("match-")))


def sweep(checkpoint: pathlib.Path | list[pathlib.Path], matches: int = 400) -> dict:
    """A checkpoint (or one of its network files; several: their ensemble, the mean of their
    Q-values) swept at 0.90: the sweep's JSON line."""
    paths = checkpoint if isinstance(checkpoint, list) else [checkpoint]
    with tempfile.NamedTemporaryFile(suffix=".jsonl") as out:
        subprocess.run(
            [EVALUATOR, "sweep", "--checkpoint", *map(str, paths), "--skills", "0.9",
             "--matches", str(matches), "--json", out.name],
            check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        return json.loads(pathlib.Path(out.name).read_text().splitlines()[0])


def agreement(regret: dict, kind: str) -> float:
    """The agreement in % at a kind of decision; nan where the matches never met it (a network
    that never comes to the net), which no target then asks of it."""
    return 100 * regret[kind]["agreement"] if kind in regret else NAN


def point_targets(result: dict) -> tuple[float, float, float, float, bool]:
    """A sweep against the point targets at 0.90: the exact gap (points, shown both fatigues at
    1), the regret (pp), the agreement at the baseline and at the net (%), and whether all four
    are met (gap at most 0.3, regret at most 0.01 pp, agreement at least 80% and 99.5%)."""
    exact = result["policy_exact"]
    match_win = next(r["match_win"] for r in exact["readings"] if r["fatigue"] == 1.0)
    gap = 100 * (exact["optimum_match_win"] - match_win)
    regret = result["regret"]
    pp = 100 * regret["all"]["regret"]
    baseline, net = agreement(regret, "rally_baseline"), agreement(regret, "rally_net")
    ok = gap <= 0.3 and pp <= 0.01 and not baseline < 80 and not net < 99.5
    return gap, pp, baseline, net, ok


# The 97.5% quantile of Student's t, by degrees of freedom (1-30; beyond, the normal's).
T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
        2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
        2.060, 2.056, 2.052, 2.048, 2.045, 2.042)


def t_interval(values):
    """Mean and the half-width of a 95% Student-t interval (no width for one value)."""
    if len(values) < 2:
        return values[0], 0.0
    t = T975[len(values) - 2] if len(values) - 1 <= len(T975) else 1.960
    return statistics.mean(values), t * statistics.stdev(values) / math.sqrt(len(values))


def wilson(wins: int, n: int) -> tuple[float, float]:
    """The 95% Wilson interval of a rate of wins in n."""
    z = 1.96
    p = wins / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half
