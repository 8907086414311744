"""`bob-sim export RUN`: a run's windowed Xi/Theta series as CSV.

RUN is a run directory: of bob-fleet (run.json, or metrics.json when the run was cut short) or of
`bob-sim run --out` (result.json, one series per replica). The CSV has the columns
`step,replica,xi,theta` (one row per window and replica; `step` is the window's last step) after
comment lines (`# `) with the seed, the code version and the full config as JSON.
"""

import argparse
import csv
import json
import sys
from pathlib import Path

from bob_interfaces.validation import ParameterError

SOURCES = ("run.json", "metrics.json", "result.json")  # the first one present with a series is read
COLUMNS = ("step", "replica", "xi", "theta")


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "export", help="write a run's Xi/Theta series as CSV",
        description=f"Write the windowed Xi/Theta series of a run directory ({', '.join(SOURCES)}) as CSV.",
    )  # fmt: skip
    parser.add_argument("run", type=Path, metavar="RUN", help="a bob-fleet or bob-sim run --out directory")
    parser.add_argument("--out", metavar="FILE", help="the CSV to write, or - for stdout (default: RUN/series.csv)")
    parser.set_defaults(handler=handle)


def read_run(run: Path) -> tuple[dict, dict]:
    """(the record that holds the series, the series) of a run directory."""
    for name in SOURCES:
        try:
            record = json.loads((run / name).read_text())
        except (OSError, ValueError):
            continue
        if isinstance(record, dict) and isinstance(record.get("series"), dict):
            return record, record["series"]
    raise ParameterError("RUN", str(run), f"a run directory with a series in one of {', '.join(SOURCES)}")


def rows(series: dict) -> list[tuple[int, int, float, float]]:
    """(step, replica, xi, theta) rows; a replica's values are a list per window, a fleet's a number."""
    steps, xis, thetas = series.get("step"), series.get("xi"), series.get("theta")
    if not (isinstance(steps, list) and isinstance(xis, list) and isinstance(thetas, list)) or len(xis) != len(thetas):
        raise ParameterError("series", "malformed", "lists step, xi and theta")
    per_replica = xis and isinstance(xis[0], list)
    xis, thetas = (xis, thetas) if per_replica else ([xis], [thetas])
    out = []
    for replica, (xs, ts) in enumerate(zip(xis, thetas, strict=True)):
        if len(xs) != len(steps) or len(ts) != len(steps):
            raise ParameterError("series", "malformed", "one xi and one theta per step")
        out += [(int(s), replica, float(x), float(t)) for s, x, t in zip(steps, xs, ts, strict=True)]
    return sorted(out)


def write_csv(record: dict, series: dict, stream) -> int:
    table = rows(series)
    stream.write(f"# seed: {record.get('seed')}\n# version: {record.get('version')}\n")
    stream.write(f"# config: {json.dumps(record.get('config'), sort_keys=True)}\n")
    writer = csv.writer(stream, lineterminator="\n")
    writer.writerow(COLUMNS)
    writer.writerows((step, replica, repr(xi), repr(theta)) for step, replica, xi, theta in table)
    return len(table)


def handle(args: argparse.Namespace) -> int:
    record, series = read_run(args.run)
    table = rows(series)  # checked before anything is written
    if args.out == "-":
        write_csv(record, series, sys.stdout)
        return 0
    out = Path(args.out) if args.out else args.run / "series.csv"
    with open(out, "w", newline="") as stream:
        write_csv(record, series, stream)
    print(f"{out} ({len(table)} rows)")
    return 0
