"""Running rclpy nodes: an EventsExecutor driven by a spin_once loop, with our own signal handling.

Measured here: EventsExecutor.spin() hangs and ignores SIGTERM, while a spin_once loop works and is
several times cheaper per callback than the SingleThreadedExecutor. rclpy's own signal handlers are
off; SIGINT/SIGTERM set a flag the loop checks. Teardown is bounded by a watchdog, since destroying
a node was seen to hang.
"""

import faulthandler
import signal
from collections.abc import Callable, Iterable

import rclpy
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

TEARDOWN_SECONDS = 5.0


class StopFlag:
    """Set by SIGINT/SIGTERM, or by a node that has finished."""

    def __init__(self) -> None:
        self.stopped = False
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self.stop)

    def stop(self, *_: object) -> None:
        self.stopped = True


def init(args: list[str] | None = None) -> StopFlag:
    """rclpy.init without rclpy's signal handlers; returns the flag our handlers set."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    return StopFlag()


def spin(nodes: Iterable[Node], flag: StopFlag, done: Callable[[], bool] = lambda: False) -> None:
    """Spin the nodes until a signal, `done()`, or rclpy shutdown; then tear down within a bound."""
    nodes = list(nodes)
    executor = EventsExecutor()
    for node in nodes:
        executor.add_node(node)
    try:
        while not flag.stopped and not done() and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        faulthandler.dump_traceback_later(TEARDOWN_SECONDS, exit=True)
        for node in nodes:
            executor.remove_node(node)
            node.destroy_node()
        rclpy.try_shutdown()
        faulthandler.cancel_dump_traceback_later()
