"""Running rclpy nodes: an EventsExecutor driven by a spin_once loop, with our own signal handling.

Measured here: EventsExecutor.spin() hangs and ignores SIGTERM, while a spin_once loop works and is
several times cheaper per callback than the SingleThreadedExecutor. rclpy's own signal handlers are
off; SIGINT/SIGTERM set a flag the loop checks. Teardown is bounded by a watchdog, since destroying
a node was seen to hang.
"""

import faulthandler
import signal
import sys
import time
from collections.abc import Callable, Iterable, Sequence

import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterValueException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.publisher import Publisher
from rclpy.signals import SignalHandlerOptions

from bob_interfaces.validation import ParameterError

TEARDOWN_SECONDS = 5.0


class StopFlag:
    """Set by SIGINT/SIGTERM, or by a node that has finished."""

    def __init__(self) -> None:
        self.stopped = False
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, self.stop)

    def stop(self, *_: object) -> None:
        self.stopped = True


def matched_by(node: Node, publisher: Publisher, reader: str) -> bool:
    """Whether node `reader` subscribes to `publisher`'s topic and every subscription `node` knows of has
    matched the publisher (a reader that sees the publisher may not be matched by it yet: VOLATILE
    samples published before that are lost to it)."""
    subscriptions = node.get_subscriptions_info_by_topic(publisher.topic_name)
    known = any(info.node_name == reader for info in subscriptions)
    return known and publisher.get_subscription_count() >= len(subscriptions)


def wait_for_acks(publishers: Iterable[Publisher], seconds: float) -> None:
    """Let every reader acknowledge what the publishers sent, before the process exits (a reader was
    seen to miss the last messages otherwise); bounded, as a dead node's reader never acknowledges."""
    deadline = time.monotonic() + seconds
    for publisher in publishers:
        publisher.wait_for_all_acked(Duration(seconds=max(0.0, deadline - time.monotonic())))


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


def run(
    program: str,
    make: Callable[[], Sequence[Node]],
    args: list[str] | None = None,
    done: Callable[[], bool] = lambda: False,
    on_exit: Callable[[], None] = lambda: None,
) -> int:
    """A node program: init, build the nodes (a rejected parameter exits 2 naming it), spin, clean up."""
    flag = init(args)
    try:
        nodes = make()
    except (InvalidParameterValueException, ParameterError) as error:
        print(f"{program}: parameter rejected: {error}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    try:
        spin(nodes, flag, done)
    finally:
        on_exit()
    return 0


def run_finishing(
    program: str, make: Callable[[], Node], args: list[str] | None, finish: Callable[[Node], None]
) -> int:
    """`run` for a program of one node that ends itself: spin until its `finished` flag is set, and
    on any exit (signal, error) call `finish(node)` so it writes what it has."""
    built: list[Node] = []

    def make_one() -> list[Node]:
        built.append(make())
        return built

    return run(program, make_one, args, done=lambda: built[0].finished, on_exit=lambda: built and finish(built[0]))
