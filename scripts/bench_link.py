"""Benchmark of tracking over a lossy radio link: Xi and Theta of the fleet against the beacon loss p.

    .venv/bin/python scripts/bench_link.py [--agents 20] [--steps 2000] [--seeds 2] [--delay 0] [--json]

Each point is the mean over seeds of lockstep `bob-fleet` runs of the evasive preset (30% fast), so
the degradation comes from the link alone; p = 0 is the baseline of the ratios.
"""

import argparse
import json
import tempfile
from pathlib import Path

from bench_fleet import fleet

LOSSES = (0.0, 0.1, 0.3, 0.5)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=20)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--delay", type=int, default=0, help="largest beacon delay in steps")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    common = ["--agents", str(args.agents), "--fast", str(round(0.3 * args.agents)), "--steps", str(args.steps)]
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        for loss in LOSSES:
            link = ["--link-loss", str(loss), "--link-delay", str(args.delay)]
            runs = [
                fleet(Path(scratch) / f"p{loss}s{seed}", *common, *link, "--seed", str(seed))
                for seed in range(1, args.seeds + 1)
            ]
            xi = sum(r["xi"] for r in runs) / len(runs)
            theta = sum(r["theta"] for r in runs) / len(runs)
            rows.append({"loss": loss, "delay": args.delay, "xi": xi, "theta": theta, "seeds": args.seeds})
    if args.json:
        print(json.dumps(rows))
        return
    print(f"Xi against link loss: {args.agents} buoys, {args.steps} steps, {args.seeds} seeds, delay <= {args.delay}")
    print(f"{'p':>5} {'Xi':>8} {'Xi/Xi(0)':>9} {'Theta':>8}")
    for row in rows:
        ratio = row["xi"] / rows[0]["xi"] if rows[0]["xi"] else float("nan")
        print(f"{row['loss']:>5.1f} {row['xi']:>8.4f} {ratio:>9.3f} {row['theta']:>8.4f}")


if __name__ == "__main__":
    main()
