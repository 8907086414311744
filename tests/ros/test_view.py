"""The browser view in a real headless Chromium: live against a running fleet, and replaying a bag."""

import json
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

from browser import HeadlessChromium
from conftest import run_fleet, run_fleet_as
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore
from view_checks import changed_pixels, drawn_buoys, frozen

from bob_interfaces import events, topics
from bob_sim.ros.fleet.run import FleetRun

AGENTS = 8


def watch_twice(url: str, profile: Path, out: dict) -> None:
    """Open the page, freeze it twice 2 s apart; what the page and the screenshots showed, into `out`."""
    browser = HeadlessChromium(profile)
    try:
        browser.open(url)
        browser.wait_for("bobView.frame && bobView.frame.step > 3 && bobView.series.length > 3")
        out["first"] = frozen(browser)
        time.sleep(2.0)
        out["second"] = frozen(browser)
        out["stats"] = json.loads(browser.evaluate("JSON.stringify(document.getElementById('stats').dataset)"))
    except BaseException as error:
        out["error"] = error
    finally:
        browser.close()


class ViewedFleet(FleetRun):
    """bob-fleet --view, with the page watched in a thread from the view's URL event while the fleet runs."""

    def __init__(self, *args, profile: Path, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.profile, self.seen, self.watcher = profile, {}, None

    def handle(self, source: str, line: str | None) -> None:
        super().handle(source, line)
        if source == "view" and line and self.watcher is None:
            self.seen["url"] = events.parse(line)[1]["url"]
            self.watcher = threading.Thread(target=watch_twice, args=(self.seen["url"], self.profile, self.seen))
            self.watcher.start()


def test_the_live_view_shows_every_buoy_and_moves(tmp_path: Path) -> None:
    run_dir = tmp_path / "run"
    argv = ["--agents", str(AGENTS), "--fast", "3", "--k", "3", "--arena", "10", "--steps", "200",
            "--mode", "realtime", "--rate", "10", "--view", "--out", str(run_dir), "--json"]  # fmt: skip
    status, fleet = run_fleet_as(ViewedFleet, argv, profile=tmp_path / "chromium")
    assert fleet.watcher is not None, "the view node never reported its URL"
    fleet.watcher.join(timeout=60)
    assert status == 0
    seen = fleet.seen
    if "error" in seen:
        raise seen["error"]
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/", seen["url"])
    (frame1, info, rect, shot1), (frame2, _, _, shot2) = seen["first"], seen["second"]
    assert info["source"] == "live" and info["arena"] == 10.0
    assert seen["stats"]["buoys"] == str(AGENTS) and seen["stats"]["targets"] == "1"
    for frame, shot in ((frame1, shot1), (frame2, shot2)):
        assert len(frame["agents"]) == AGENTS and len(frame["modes"]) == AGENTS
        drawn, checked = drawn_buoys(frame, info, rect, shot)
        assert checked >= 2 and drawn == checked, (drawn, checked)
    assert frame2["step"] >= frame1["step"] + 10  # 2 s at 10 steps/s
    assert frame2["agents"] != frame1["agents"]
    assert changed_pixels(shot1, shot2, rect) > 200  # the buoys and the target moved on the screen


def bag_frames(bag: Path) -> dict[int, list[tuple[float, float]]]:
    store = get_typestore(Stores.ROS2_JAZZY)
    with Reader(bag) as reader:
        wanted = [c for c in reader.connections if c.topic == topics.SWARM_AGENTS]
        return {
            stamp // 1_000_000_000: [(p.position.x, p.position.y) for p in store.deserialize_cdr(raw, c.msgtype).poses]
            for c, stamp, raw in reader.messages(connections=wanted)
        }


def test_the_view_replays_a_recorded_bag(tmp_path: Path) -> None:
    run_dir, steps = tmp_path / "run", 120
    result = run_fleet(run_dir, "--agents", "6", "--fast", "2", "--k", "2", "--arena", "8", "--steps", str(steps),
                       "--seed", "5", "--record")  # fmt: skip
    replay = subprocess.Popen(
        [sys.executable, "-m", "bob_sim.cli", "view", str(run_dir), "--rate", "20"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    browser = None
    try:
        url = re.search(r"http://127\.0\.0\.1:\d+/", replay.stdout.readline()).group(0)
        browser = HeadlessChromium(tmp_path / "chromium")
        browser.open(url)
        # the replay starts over after the last step: the first frame well before it, the second the last
        browser.wait_for(f"bobView.frame && bobView.frame.step > 10 && bobView.frame.step < {steps - 40}", timeout=60)
        frame1, info, rect, shot1 = frozen(browser)
        browser.wait_for(f"bobView.frame && bobView.frame.step == {steps}", timeout=60)
        frame2, _, _, shot2 = frozen(browser)
        series = json.loads(browser.evaluate("JSON.stringify(bobView.series)"))
    finally:
        if browser:
            browser.close()
        replay.terminate()
        replay.wait(timeout=10)
    assert info["source"] == "replay" and info["arena"] == 8.0
    recorded = bag_frames(run_dir / "bag")
    for frame, shot in ((frame1, shot1), (frame2, shot2)):
        assert frame["agents"] == [[round(x, 4), round(y, 4)] for x, y in recorded[frame["step"]]]
        drawn, checked = drawn_buoys(frame, info, rect, shot)
        assert checked >= 2 and drawn == checked, (drawn, checked)
    assert changed_pixels(shot1, shot2, rect) > 200
    assert series[-1] == [steps, result["xi"], result["theta"]]  # the run's final Xi and Theta
    assert [point[0] for point in series] == list(range(series[0][0], steps + 1))
