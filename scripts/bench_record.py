"""Benchmark of `bob-fleet --record`: lockstep steps/s of the same 50-buoy run with and without the recorder.

    .venv/bin/python scripts/bench_record.py [--agents 50] [--steps 500] [--repeats 3] [--json]

Runs alternate (plain, recorded, plain, ...) so that load from elsewhere on the machine falls on
both; the figure is the ratio of the median rates. Also the recorder's CPU per step (from its
readiness to the last step, so without start-up and closing), messages per step and the bag size.
"""

import argparse
import json
import statistics
import tempfile
from pathlib import Path

from bench_fleet import fleet


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, default=50)
    parser.add_argument("--steps", type=int, default=500)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    common = ["--agents", str(args.agents), "--fast", str(round(args.agents * 0.3)), "--steps", str(args.steps)]
    rates: dict[str, list[float]] = {"plain": [], "record": []}
    recorder_cpu, bag_bytes, messages = [], [], []
    with tempfile.TemporaryDirectory() as scratch:
        for r in range(args.repeats):
            rates["plain"].append(fleet(Path(scratch) / f"plain{r}", *common)["steps_per_second"])
            out = Path(scratch) / f"record{r}"
            result = fleet(out, *common, "--record")
            rates["record"].append(result["steps_per_second"])
            recorder_cpu.append(result["bag"]["recording_cpu_s"])
            messages.append(result["bag"]["messages"])
            bag_bytes.append(sum(f.stat().st_size for f in (out / "bag").iterdir()))
    plain, record = statistics.median(rates["plain"]), statistics.median(rates["record"])
    summary = {
        "agents": args.agents,
        "steps": args.steps,
        "steps_per_second": rates,
        "ratio_recorded_to_plain": record / plain,
        "recorder_cpu_ms_per_step": 1000 * statistics.median(recorder_cpu) / args.steps,
        "messages_per_step": statistics.median(messages) / args.steps,
        "bag_mb_per_1000_steps": statistics.median(bag_bytes) / args.steps / 1000,
    }
    if args.json:
        print(json.dumps(summary))
        return
    print(f"bob-fleet --record, evasive preset, {args.agents} buoys, {args.steps} steps, {args.repeats} runs each")
    print(f"  steps/s without: {', '.join(f'{x:.1f}' for x in rates['plain'])}   (median {plain:.1f})")
    print(f"  steps/s with:    {', '.join(f'{x:.1f}' for x in rates['record'])}   (median {record:.1f})")
    print(f"  recorded / plain: {summary['ratio_recorded_to_plain']:.3f}")
    cpu, size = summary["recorder_cpu_ms_per_step"], summary["bag_mb_per_1000_steps"]
    print(f"  recorder CPU while recording {cpu:.2f} ms/step, {summary['messages_per_step']:.0f} messages/step, "
          f"{size:.2f} MB per 1000 steps")  # fmt: skip


if __name__ == "__main__":
    main()
