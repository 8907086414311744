"""Drawings of a run: a recording of replica 0, still frames (PNG) and animations (GIF, MP4).

The look follows the seed paper's clustering figure: slow BoB-0 buoys as black crosses, fast BoB-1
buoys as blue crosses, each target as a dark blue disc of the sensing radius rho (in data units).
Buoys in the tracking state are drawn as bold filled crosses. Figures are built on
`matplotlib.figure.Figure` with the Agg canvas, so no pyplot global state is touched.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import animation
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle

from bob_interfaces.validation import ParameterError, check_int
from bob_sim.engine.batch import BatchSimulation
from bob_sim.scenario import Scenario

SLOW_COLOUR = "black"
FAST_COLOUR = "tab:blue"
TARGET_COLOUR = "darkblue"
SNAPSHOT_SUFFIXES = (".png",)
ANIMATION_SUFFIXES = (".gif", ".mp4")
FIGURE_SIZE = (8.0, 5.8)  # inches; the square arena on the left, the legend on the right
DPI = 100


@dataclass(frozen=True)
class Recording:
    """Kept frames of one replica: F frames of N agents and J targets."""

    positions: np.ndarray  # (F, N, 2) agent x, y
    tracking: np.ndarray  # (F, N) bool: agent in the tracking state
    attraction: np.ndarray  # (F, N, 2) attraction point px, py (meaningless where has_attraction is False)
    has_attraction: np.ndarray  # (F, N) bool
    targets: np.ndarray  # (F, J, 2) target x, y
    steps: np.ndarray  # (F,) step number of each frame (0: the initial state)
    is_fast: np.ndarray  # (N,) bool: BoB-1
    arena: float  # L: the arena is [-L/2, L/2]^2
    sensing_radius: float  # rho
    name: str = ""  # scenario name, for titles

    @property
    def frames(self) -> int:
        return len(self.steps)


def record(scenario: Scenario, steps: int, every: int = 1) -> Recording:
    """Run replica 0 of `scenario` and keep steps 0, every, 2 every, ... up to `steps`.

    Keeps `steps // every + 1` frames; memory is proportional to the frames kept, not to `steps`.
    Steps after the last kept frame are not simulated.
    """
    steps = check_int("steps", steps, 0)
    every = check_int("--every", every, 1)
    frames = steps // every + 1
    n, j = scenario.agents, scenario.target_count
    positions = np.empty((frames, n, 2))
    tracking = np.empty((frames, n), bool)
    attraction = np.empty((frames, n, 2))
    has_attraction = np.empty((frames, n), bool)
    targets = np.empty((frames, j, 2))
    sim = BatchSimulation(scenario, replicas=1)
    for f in range(frames):
        if f:
            sim.advance(every)
        agents, objects = sim.agents[0], sim.targets[0]
        positions[f, :, 0], positions[f, :, 1] = agents["x"], agents["y"]
        tracking[f] = agents["tracking"]
        attraction[f, :, 0], attraction[f, :, 1] = agents["attraction_x"], agents["attraction_y"]
        has_attraction[f] = agents["has_attraction"]
        targets[f, :, 0], targets[f, :, 1] = objects["x"], objects["y"]
    return Recording(
        positions=positions,
        tracking=tracking,
        attraction=attraction,
        has_attraction=has_attraction,
        targets=targets,
        steps=np.arange(frames, dtype=np.int64) * every,
        is_fast=np.array([scenario.is_fast(i) for i in range(n)], bool),
        arena=float(scenario.world.arena),
        sensing_radius=float(scenario.world.sensing_radius),
        name=scenario.name,
    )


def draw_frame(ax: Axes, recording: Recording, index: int, attraction_lines: bool = False) -> None:
    """Draw frame `index` of `recording` on `ax` (cleared first)."""
    ax.clear()
    _Scene(ax, recording, attraction_lines).show(index)


class _Scene:
    """The artists of a drawing, made once; `show(index)` moves them to a frame (cheap, for animations)."""

    def __init__(self, ax: Axes, recording: Recording, attraction_lines: bool) -> None:
        self.ax, self.recording = ax, recording
        half = recording.arena / 2
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x (model units)")
        ax.set_ylabel("y (model units)")
        ax.legend(handles=_legend_handles(recording), loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=9)
        rho = recording.sensing_radius
        self.discs = [
            ax.add_patch(Circle((0.0, 0.0), rho, color=TARGET_COLOUR, alpha=0.9, zorder=1))
            for _ in range(recording.targets.shape[1])
        ]
        self.lines = None
        if attraction_lines:
            self.lines = ax.add_collection(LineCollection([], linewidths=0.6, alpha=0.45, zorder=2), autolim=False)
        self.marks = {}
        empty = np.empty((0, 2))
        for fast, colour in ((False, SLOW_COLOUR), (True, FAST_COLOUR)):
            self.marks[fast, False] = ax.scatter(*empty.T, marker="x", s=30, linewidths=1.2, c=colour, zorder=3)
            self.marks[fast, True] = ax.scatter(*empty.T, marker="X", s=60, linewidths=0.4, c=colour, zorder=4)

    def show(self, index: int) -> None:
        recording, fast = self.recording, self.recording.is_fast
        pos, tracking = recording.positions[index], recording.tracking[index]
        for disc, target in zip(self.discs, recording.targets[index], strict=True):
            disc.set_center(tuple(target))
        if self.lines is not None:
            pulled = recording.has_attraction[index]
            self.lines.set_segments(np.stack([pos[pulled], recording.attraction[index][pulled]], axis=1))
            self.lines.set_colors([FAST_COLOUR if f else SLOW_COLOUR for f in fast[pulled]])
        for (is_fast, engaged), marks in self.marks.items():
            marks.set_offsets(pos[(fast == is_fast) & (tracking == engaged)])
        slow_n, fast_n, engaged_n = int((~fast).sum()), int(fast.sum()), int(tracking.sum())
        step = int(recording.steps[index])
        self.ax.set_title(f"step {step}: {slow_n} BoB-0, {fast_n} BoB-1, {engaged_n} tracking")


def _legend_handles(recording: Recording) -> list:
    """The same legend on every frame: the agent types present, searching and tracking, and the target."""
    handles = []
    types = [(False, SLOW_COLOUR, "BoB-0 (slow)"), (True, FAST_COLOUR, "BoB-1 (fast)")]
    for is_fast, colour, label in types:
        if (recording.is_fast == is_fast).any():
            handles.append(Line2D([], [], ls="", marker="x", ms=6, mew=1.2, color=colour, label=f"{label}, search"))
            handles.append(Line2D([], [], ls="", marker="X", ms=8, mew=0.4, color=colour, label=f"{label}, tracking"))
    target = f"target (disc: ρ = {recording.sensing_radius:g})"
    handles.append(Line2D([], [], ls="", marker="o", ms=10, color=TARGET_COLOUR, label=target))
    return handles


def _figure() -> tuple[Figure, Axes]:
    fig = Figure(figsize=FIGURE_SIZE, dpi=DPI)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0.08, 0.09, 0.6, 0.83))
    return fig, ax


def check_snapshot_path(path: str | Path) -> Path:
    """`path` if it names a PNG file, else ParameterError."""
    path = Path(path)
    if path.suffix.lower() not in SNAPSHOT_SUFFIXES:
        raise ParameterError("--out", str(path), "a .png path")
    return path


def check_animation_path(path: str | Path) -> Path:
    """`path` if it names a .gif, or a .mp4 with ffmpeg available; else ParameterError."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise ParameterError("--out", str(path), "a path ending in " + " or ".join(ANIMATION_SUFFIXES))
    if suffix == ".mp4" and not animation.writers.is_available("ffmpeg"):
        raise ParameterError("--out", str(path), "a .gif path (ffmpeg is not installed for .mp4)")
    return path


def save_snapshot(recording: Recording, path: str | Path, index: int = -1, attraction_lines: bool = False) -> Path:
    """Write frame `index` (default: the last) as a PNG; returns the path."""
    path = check_snapshot_path(path)
    if not -recording.frames <= index < recording.frames:
        raise ParameterError("index", index, f"a frame index in [-{recording.frames}, {recording.frames - 1}]")
    fig, ax = _figure()
    draw_frame(ax, recording, index, attraction_lines)
    fig.savefig(path, format="png", dpi=DPI)
    return path


def save_animation(recording: Recording, path: str | Path, fps: float = 10, attraction_lines: bool = False) -> Path:
    """Write every frame as an animated GIF (Pillow) or MP4 (ffmpeg), chosen by the suffix; returns the path."""
    path = check_animation_path(path)
    if isinstance(fps, bool) or not isinstance(fps, int | float) or not fps > 0 or not np.isfinite(fps):
        raise ParameterError("--fps", fps, "a finite number > 0")
    fig, ax = _figure()
    scene = _Scene(ax, recording, attraction_lines)
    gif = path.suffix.lower() == ".gif"
    writer = animation.PillowWriter(fps=fps) if gif else animation.FFMpegWriter(fps=fps)
    with writer.saving(fig, str(path), DPI):
        for index in range(recording.frames):
            scene.show(index)
            writer.grab_frame()
    return path
