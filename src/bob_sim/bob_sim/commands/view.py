"""`bob-sim view BAG`: replay a recorded fleet (bob-fleet --record) in the browser view.

Serves the live view's page on http://127.0.0.1:PORT/ and plays the bag's frames and Xi/Theta into
it at --rate steps a second, over again after the last one, until Ctrl-C.
"""

import argparse
import math
import threading
from pathlib import Path

from bob_interfaces.validation import ParameterError
from bob_sim.viewing.server import Feed, ViewServer


def add_parser(commands: argparse._SubParsersAction) -> None:
    parser = commands.add_parser(
        "view", help="replay a recorded bag in the browser view",
        description="Serve the browser view on localhost and replay a bob-fleet --record bag in it.",
    )  # fmt: skip
    parser.add_argument("bag", type=Path, metavar="BAG", help="the bag directory (or the run directory holding bag/)")
    parser.add_argument("--port", type=int, default=0, help="TCP port on 127.0.0.1 (default: a free one)")
    parser.add_argument("--rate", type=float, default=20.0, metavar="STEPS_PER_S", help="replay speed (default: 20)")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace, stop: threading.Event | None = None) -> int:
    from bob_sim.viewing.replay import Replay, read_recording  # reads ROS messages: only when replaying

    if not (math.isfinite(args.rate) and args.rate > 0):
        raise ParameterError("--rate", args.rate, "a finite number of steps per second > 0")
    if not 0 <= args.port <= 65535:
        raise ParameterError("--port", args.port, "a TCP port in [0, 65535] (0: a free one)")
    recording = read_recording(args.bag)
    if not recording.frames:
        raise ParameterError("BAG", str(args.bag), "a bag holding /swarm/agents, /swarm/targets and /swarm/modes")
    world = recording.config["world"]
    title = f"replay of {args.bag} ({len(recording.frames)} steps, {args.rate:g} steps/s)"
    info = {"arena": world["arena"], "sensing_radius": world["sensing_radius"], "source": "replay", "title": title}
    feed = Feed(info)
    try:
        server = ViewServer(feed, args.port).start()
    except OSError as error:
        raise ParameterError("--port", args.port, f"a free TCP port on 127.0.0.1 ({error.strerror})") from None
    replay = Replay(recording, feed, args.rate).start()
    print(f"bob-sim view: {server.url} (Ctrl-C stops)", flush=True)
    try:
        (stop or threading.Event()).wait()
    except KeyboardInterrupt:
        pass
    finally:
        replay.stop()
        server.stop()
    return 0
