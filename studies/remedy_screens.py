#!/usr/bin/env python3
"""The remedy's screens in one table (docs/results/pacing-protocol/causes/README.md): for each
`avg-half` screen (the strategy preset with `--average-share 0.5 --final-weights playing`), what
its final weights play at 0.90 as its screen file records it (the sweep's return, the rally shots
from the baseline, the exact match-win in the fatigue-free model) and the end-of-run verdict.

    studies/remedy_screens.py [NAME]   (default avg-half)
"""
import pathlib
import re
import sys

SCREENS = pathlib.Path(__file__).resolve().parent.parent / "docs/results/pacing-protocol/screens"
RETURNS = ["aggressive", "neutral", "block"]


def cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def row(path: pathlib.Path) -> str:
    text = path.read_text()
    seed = re.search(r"seed (\d+)", text).group(1)
    training = re.search(r"^training: (\d+) s", text, re.M).group(1)
    ends = re.search(r"^the run (not degraded|degraded)", text, re.M)
    dqn = [cells(l) for l in text.splitlines() if l.startswith("| dqn:")]
    usage, regret, exact = dqn[1], dqn[2], dqn[3]
    returns = dict(zip(RETURNS, map(float, usage[5:8])))
    ret = " / ".join(f"{name} {share:.0f}%" for name, share in returns.items() if share >= 1)
    rally = f"{float(usage[9]):.1f} / {float(usage[10]):.1f} / {float(usage[11]):.1f}"
    verdict = "degraded" if ends and ends.group(1) == "degraded" else "not degraded"
    return (f"| {seed} | {training} | {ret} | {rally} | {exact[2]} | {exact[4]} | "
            f"{regret[6].split('/')[1].strip()} | {verdict} |")


def main(argv: list[str]) -> None:
    name = argv[0] if argv else "avg-half"
    print("| seed | training s | return | rally shots: neutral / approach / lob % | exact match-win % "
          "| short of the point optimum (points) | agreement, all decisions % | end of run |")
    print("|---|---|---|---|---|---|---|---|")
    for path in sorted(SCREENS.glob(f"{name}-seed-*.md")):
        print(row(path))


if __name__ == "__main__":
    main(sys.argv[1:])
