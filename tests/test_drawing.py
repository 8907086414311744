"""`bob-sim snapshot` / `bob-sim animate`: recordings of replica 0, PNG snapshots, GIF animations, clear errors."""

from pathlib import Path

import numpy as np
import pytest
from matplotlib.collections import LineCollection, PathCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from PIL import Image

from bob_sim.cli import main
from bob_sim.engine.batch import BatchSimulation
from bob_sim.experiments import drawing
from bob_sim.scenario import load_scenario

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
SMALL = ["--agents", "6", "--fast", "2", "--k", "2", "--arena", "8"]
SMALL_OVERRIDES = {"fleet.agents": 6, "fleet.fast": 2, "fleet.k": 2, "world.arena": 8.0}


def test_snapshot_writes_a_png(tmp_path: Path, capsys) -> None:
    out = tmp_path / "shots" / "final.png"
    assert main(["snapshot", *SMALL, "--steps", "100", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    assert out.read_bytes()[:8] == PNG_SIGNATURE
    with Image.open(out) as image:
        assert image.format == "PNG"
        width, height = image.size
        assert 400 <= width <= 2000 and 300 <= height <= 2000
        image.load()
        colours = np.unique(np.asarray(image.convert("RGB")).reshape(-1, 3), axis=0)
        assert len(colours) > 2  # something was drawn on the white page


def test_recording_keeps_every_nth_step_and_marks_the_last_agents_fast() -> None:
    scenario = load_scenario("evasive", {**SMALL_OVERRIDES, "run.seed": 3})
    recording = drawing.record(scenario, steps=50, every=7)
    frames, n = 50 // 7 + 1, 6
    assert recording.frames == frames
    assert recording.steps.tolist() == [7 * f for f in range(frames)]
    assert recording.positions.shape == (frames, n, 2) and recording.attraction.shape == (frames, n, 2)
    assert recording.tracking.shape == (frames, n) and recording.has_attraction.shape == (frames, n)
    assert recording.targets.shape == (frames, 1, 2)
    assert recording.is_fast.tolist() == [False] * 4 + [True] * 2
    assert recording.arena == 8.0 and recording.sensing_radius == scenario.world.sensing_radius
    # frame 0 is the initial state and frame f is the state after 7 f steps, as the batch engine has it
    sim = BatchSimulation(scenario, replicas=1)
    for f in range(frames):
        if f:
            sim.advance(7)
        agents = sim.agents[0]
        assert np.array_equal(recording.positions[f], np.column_stack([agents["x"], agents["y"]]))
        assert np.array_equal(recording.tracking[f], agents["tracking"])
        assert np.array_equal(recording.targets[f], np.column_stack([sim.targets[0]["x"], sim.targets[0]["y"]]))


def test_animation_gif_has_one_frame_per_kept_step(tmp_path: Path, capsys) -> None:
    out = tmp_path / "run.gif"
    assert main(["animate", *SMALL, "--steps", "40", "--every", "10", "--fps", "5", "--out", str(out)]) == 0
    assert capsys.readouterr().out.strip() == str(out)
    with Image.open(out) as image:
        assert image.format == "GIF"
        assert image.n_frames == 40 // 10 + 1
        assert image.info["duration"] == 200


def test_snapshot_and_animate_default_to_short_runs(monkeypatch, tmp_path: Path) -> None:
    asked = []

    def fake_record(scenario, steps, every=1):
        asked.append((scenario.run.steps, steps, every))
        raise KeyboardInterrupt  # stop before simulating

    monkeypatch.setattr(drawing, "record", fake_record)
    assert main(["snapshot", *SMALL, "--out", str(tmp_path / "a.png")]) == 130
    assert main(["animate", *SMALL, "--out", str(tmp_path / "a.gif")]) == 130
    assert asked == [(2000, 2000, 2000), (1000, 1000, 10)]


@pytest.mark.parametrize(
    ("args", "name"),
    [
        (["snapshot", "--out", "{tmp}/final.jpg"], "--out"),
        (["snapshot", "--out", "{tmp}/final"], "--out"),
        (["animate", "--out", "{tmp}/run.avi"], "--out"),
        (["animate", "--out", "{tmp}/run.mp4"], "--out"),  # ffmpeg made unavailable below
        (["animate", "--every", "0", "--out", "{tmp}/run.gif"], "--every"),
        (["animate", "--fps", "0", "--out", "{tmp}/run.gif"], "--fps"),
        (["animate", "--fps", "-2", "--out", "{tmp}/run.gif"], "--fps"),
        (["snapshot", "--agents", "1", "--out", "{tmp}/final.png"], "fleet.agents"),
    ],
)
def test_bad_options_exit_2_before_simulating_and_write_nothing(
    monkeypatch, tmp_path: Path, capsys, args: list[str], name: str
) -> None:
    def no_simulation(*_args, **_kwargs):
        raise AssertionError("simulated despite a bad option")

    monkeypatch.setattr(drawing, "record", no_simulation)
    monkeypatch.setattr(drawing.animation.writers, "is_available", lambda _name: False)
    out_dir = tmp_path / "out"
    assert main([a.format(tmp=out_dir) for a in args]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and error.startswith("bob-sim: error: ") and name in error
    if "run.mp4" in args[-1]:
        assert "ffmpeg is not installed" in error
    assert not out_dir.exists()


def test_attraction_lines_change_the_image(tmp_path: Path) -> None:
    options = [*SMALL, "--seed", "0", "--steps", "200"]
    scenario = load_scenario("evasive", {**SMALL_OVERRIDES, "run.seed": 0, "run.steps": 200})
    recording = drawing.record(scenario, 200, every=200)
    pulled = recording.has_attraction[-1]
    lengths = np.hypot(*(recording.positions[-1] - recording.attraction[-1]).T)[pulled]
    assert (lengths > 1.0).any()  # precondition: some agent is pulled towards a point a visible distance away
    plain, lines = tmp_path / "plain.png", tmp_path / "lines.png"
    assert main(["snapshot", *options, "--out", str(plain)]) == 0
    assert main(["snapshot", *options, "--attraction-lines", "--out", str(lines)]) == 0
    with Image.open(plain) as a, Image.open(lines) as b:
        assert a.size == b.size
        difference = np.abs(np.asarray(a.convert("RGB"), int) - np.asarray(b.convert("RGB"), int)).sum(axis=2)
    assert (difference > 0).sum() > 50


def test_snapshot_draws_agents_targets_and_lines_on_the_axes() -> None:
    scenario = load_scenario("evasive", {**SMALL_OVERRIDES, "run.seed": 0})
    recording = drawing.record(scenario, 200, every=100)
    ax = Figure().add_subplot()
    drawing.draw_frame(ax, recording, -1, attraction_lines=True)
    assert ax.get_xlim() == (-4.0, 4.0) and ax.get_ylim() == (-4.0, 4.0)
    assert ax.get_xlabel() == "x (model units)" and ax.get_ylabel() == "y (model units)"
    assert "200" in ax.get_title()
    discs = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(discs) == 1 and discs[0].get_radius() == recording.sensing_radius
    assert np.allclose(discs[0].get_center(), recording.targets[-1, 0])
    marks = [c for c in ax.collections if isinstance(c, PathCollection)]
    drawn = np.concatenate([c.get_offsets() for c in marks])
    assert sorted(map(tuple, drawn)) == sorted(map(tuple, recording.positions[-1]))
    assert ax.get_legend() is not None
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(lines.get_segments()) == recording.has_attraction[-1].sum()
