"""What bob-fleet tells its user: lines on stderr while it runs (none with --json), the summary at the end."""

import json
import sys

from bob_sim.ros.fleet.exits import UNHEARD


class Printer:
    def __init__(self, as_json: bool) -> None:
        self.as_json = as_json

    @property
    def on_terminal(self) -> bool:
        return sys.stderr.isatty()

    def say(self, text: str) -> None:
        """A line for the user on stderr (none with --json)."""
        if not self.as_json:
            print(f"bob-fleet: {text}", file=sys.stderr)

    def progress(self, world: dict, metrics: dict, steps: int, dead: int) -> None:
        """The progress line: on a terminal it overwrites itself."""
        if self.as_json or not world:
            return
        line = (
            f"step {world.get('step', 0)}/{steps}  {world.get('steps_per_second', 0):.1f} steps/s  "
            f"Xi {metrics.get('xi', 0):.4f}  Theta {metrics.get('theta', 0):.4f}  dead {dead}"
        )
        print(line, end="\r" if self.on_terminal else "\n", file=sys.stderr, flush=True)

    def result(self, result: dict) -> None:
        """The run's result: one JSON object on stdout with --json (without the series), else the summary."""
        if self.as_json:
            print(json.dumps({k: v for k, v in result.items() if k != "series"}))
        else:
            summary(result)


def summary(result: dict) -> None:
    print(file=sys.stderr)
    print(f"bob-fleet: {'completed' if result['ok'] else 'FAILED: ' + result['failure']}")
    xi = "n/a" if result["xi"] is None else f"{result['xi']:.4f}"
    theta = "n/a" if result["theta"] is None else f"{result['theta']:.4f}"
    rate = result["steps_per_second"] or 0.0
    print(f"  {result['steps']} steps in {result['mode']} mode, {rate:.1f} steps/s, seed {result['seed']}")
    print(f"  Xi = {xi}   Theta = {theta}")
    if "max_lateness_s" in result:
        print(f"  realtime at {result['requested_rate']} Hz: max lateness {result['max_lateness_s']:.3f} s, "
              f"p95 {result['p95_lateness_s']:.3f} s, mean {result['mean_lateness_s']:.3f} s")  # fmt: skip
    if result.get("cost_ms_per_step"):
        cost = result["cost_ms_per_step"]
        agents = 1000 * result["cpu_s"]["agents"] / max(result["steps"], 1)
        print(
            f"  per step: world {cost['world']:.2f} ms, link layer {cost['link']:.2f} ms, waiting for the nodes "
            f"{cost['wait']:.2f} ms (agents' CPU {agents:.2f} ms, start-up included)"
        )
    nodes = lambda dead: ", ".join(d["node"] + " @" + str(d["step"]) for d in dead)  # noqa: E731
    exited = [d for d in result["dead_nodes"] if d["cause"] != UNHEARD]
    if exited:
        print(f"  dead nodes (process exited): {nodes(exited)}")
    if result["lost_nodes"]:
        print(f"  LOST nodes (alive but unheard): {nodes(d for d in result['dead_nodes'] if d['cause'] == UNHEARD)}")
    if any(d["node"].startswith("target_") for d in result["dead_nodes"]):
        print("  warning: a target node died, so the target stood still from then on: Xi and Theta are "
              "not those of the scenario")  # fmt: skip
    print(f"  results: {result['run_dir']}/run.json")
    if "bag" in result:
        print(f"  bag: {result['bag']['path']} ({result['bag'].get('messages', 'no')} messages)")
