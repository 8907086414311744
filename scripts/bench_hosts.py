"""Benchmark of the multi-host rehearsal (`bob-fleet --hosts netns`, needs root): lockstep steps/s at
N = 20 and 50 across hosts (UDP between network namespaces) against the same run on shared memory
(one host), in the same command; and the time a buoy host takes to rejoin once its link is back.

    sudo .venv/bin/python scripts/bench_hosts.py [--steps 200] [--sizes 20,50] [--repeats 2] [--outages 3] [--json]

Each fleet is one `bob-fleet --json` run of the evasive preset (the same share of fast buoys as 15
of 50, k = 14, 10 agents per process: N = 20 is 2 buoy hosts, N = 50 is 5), `--repeats` times in
alternating order (medians). All runs of a size must give the same Xi and Theta (lockstep across
hosts equals shared memory). The rejoin runs a realtime 10 Hz fleet of 20 (2 buoy hosts, --timeout
1) and takes host buoy2's link down for `--down` seconds, then up, `--outages` times: the rejoin
time is from `ip link set ... up` to the world's readmission of the host's first and last buoy (its
CLOCK_MONOTONIC, the same clock as this script's). The machine's load (`uptime`) is printed with the
figures: they are only as quiet as it is.
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def fleet_command(out: Path, *args: str) -> list[str]:
    return [sys.executable, "-m", "bob_sim.ros.fleet.cli", *args, "--out", str(out), "--json"]


def result_of(done: subprocess.CompletedProcess | tuple[str, str], args: list[str]) -> dict:
    out, err = (done.stdout, done.stderr) if isinstance(done, subprocess.CompletedProcess) else done
    if not out.strip():
        raise SystemExit(f"bob-fleet {' '.join(args)} failed:\n{err[-3000:]}")
    return json.loads(out.strip().splitlines()[-1])


def size_args(n: int, steps: int) -> list[str]:
    return ["--agents", str(n), "--fast", str(round(n * 15 / 50)), "--k", "14", "--steps", str(steps),
            "--agents-per-process", "10", "--tolerate-lost"]  # fmt: skip


def throughput(scratch: Path, sizes: list[int], steps: int, repeats: int) -> list[dict]:
    """Per size, `repeats` pairs of runs (one host, across hosts; the order alternating, since the load
    drifts): the median steps/s of each, their ratio, and whether every pair gave the same Xi and Theta."""
    rows = []
    for n in sizes:
        runs: dict[str, list[dict]] = {"single": [], "netns": []}
        for r in range(repeats):
            for hosts in ("single", "netns") if r % 2 == 0 else ("netns", "single"):
                args = [*size_args(n, steps), "--hosts", hosts]
                out = scratch / f"{hosts}-{n}-{r}"
                runs[hosts].append(result_of(subprocess.run(fleet_command(out, *args), capture_output=True, text=True),
                                             args))  # fmt: skip
        rate = {hosts: statistics.median(x["steps_per_second"] for x in done) for hosts, done in runs.items()}
        every = runs["single"] + runs["netns"]
        rows.append({
            "agents": n,
            "buoy_hosts": -(-n // 10),
            "shm_steps_per_second": rate["single"],
            "netns_steps_per_second": rate["netns"],
            "ratio": rate["netns"] / rate["single"],
            "netns_startup_s": statistics.median(x["startup_s"] for x in runs["netns"]),
            "equal": len({(x["xi"], x["theta"]) for x in every}) == 1,
            "ok": all(x["ok"] and not x["lost_nodes"] for x in every),
        })  # fmt: skip
    return rows


def rejoin(scratch: Path, outages: int, down_s: float) -> dict:
    """Rejoin times (s) of host buoy2 after each outage of a realtime fleet of 20 buoys."""
    cycle = down_s + 5.0
    steps = int(10 * (outages * cycle + 8.0))
    args = [*size_args(20, steps), "--mode", "realtime", "--rate", "10", "--timeout", "1", "--hosts", "netns"]
    out = scratch / "rejoin"
    fleet = subprocess.Popen(fleet_command(out, *args), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not (out / "fleet.json").exists():
        if time.monotonic() > deadline or fleet.poll() is not None:
            raise SystemExit(f"the rejoin fleet did not start:\n{fleet.communicate()[1][-3000:]}")
        time.sleep(0.2)
    time.sleep(0.5)
    info = json.loads((out / "fleet.json").read_text())
    host = info["hosts"]["buoy2"]
    host_buoys = {f"bob_{i}" for p in info["processes"].values() if p.get("host") == "buoy2" for i in p["buoys"]}
    link = ["ip", "-n", host["namespace"], "link", "set", host["interface"]]
    ups = []
    for _ in range(outages):
        time.sleep(2.0)
        subprocess.run([*link, "down"], check=True)
        time.sleep(down_s)
        subprocess.run([*link, "up"], check=True)
        ups.append(time.monotonic())
        time.sleep(cycle - down_s - 2.0)
    result = result_of(fleet.communicate(timeout=600), args)
    back = sorted(r["monotonic_s"] for r in result["rejoined_nodes"])
    times = [min((t for t in back if t > up), default=float("nan")) - up for up in ups]
    lasts = [max((t for t in back if up < t < up + cycle), default=float("nan")) - up for up in ups]
    return {
        "outage_s": down_s,
        "outages": outages,
        "first_buoy_rejoin_s": times,
        "host_rejoin_s": lasts,
        "dead_events": len(result["dead_nodes"]),
        "others_dead": sorted({d["node"] for d in result["dead_nodes"] if d["node"] not in host_buoys}),
        "rejoined_events": len(result["rejoined_nodes"]),
        "ok": result["ok"],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="lockstep steps of each throughput run")
    parser.add_argument("--sizes", default="20,50", help="fleet sizes")
    parser.add_argument("--repeats", type=int, default=2, help="runs of each size and host mode (medians)")
    parser.add_argument("--outages", type=int, default=3, help="link outages in the rejoin run (0: none)")
    parser.add_argument("--down", type=float, default=3.0, metavar="S", help="seconds each outage lasts")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as scratch:
        rows = throughput(Path(scratch), [int(s) for s in args.sizes.split(",")], args.steps, args.repeats)
        rejoined = rejoin(Path(scratch), args.outages, args.down) if args.outages else None
    load_after = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    if args.json:
        print(json.dumps({"load": load, "load_after": load_after, "throughput": rows, "rejoin": rejoined}))
        return
    print(f"load before: {load}")
    print(f"lockstep, {args.steps} steps, 10 agents per process, medians of {args.repeats} runs each")
    print("| N | buoy hosts | shared memory steps/s | across hosts steps/s | ratio | start-up across s | equal | ok |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['agents']} | {r['buoy_hosts']} | {r['shm_steps_per_second']:.1f} | "
              f"{r['netns_steps_per_second']:.1f} | {r['ratio']:.2f} | {r['netns_startup_s']:.1f} | "
              f"{'yes' if r['equal'] else 'NO'} | {'yes' if r['ok'] else 'NO'} |")  # fmt: skip
    if rejoined:
        first = ", ".join(f"{t:.2f}" for t in rejoined["first_buoy_rejoin_s"])
        host = ", ".join(f"{t:.2f}" for t in rejoined["host_rejoin_s"])
        print(f"rejoin (realtime 10 Hz, N = 20, host buoy2 down {rejoined['outage_s']:.0f} s, "
              f"{rejoined['outages']} times): link up to first buoy back {first} s; to the host's last buoy "
              f"back {host} s; {rejoined['dead_events']} deaths, {rejoined['rejoined_events']} rejoins "
              f"(dead off that host: {', '.join(rejoined['others_dead']) or 'none'}), ok {rejoined['ok']}")  # fmt: skip
    print(f"load after: {load_after}")


if __name__ == "__main__":
    main()
