"""Fuzzed configuration (issue 5, bad input): whatever YAML file, `bob-sim run` or `bob-fleet` arguments or
`--grid` specification a user gives, the result is a Scenario that keeps the model's constraints, or one
clear ParameterError line naming the parameter, with exit status 2 and nothing written."""

import argparse
import contextlib
import io
import json
import math
import tempfile
from dataclasses import fields
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from bob_agent.params import AgentParams
from bob_interfaces.validation import INT64_MAX, ParameterError, one_line
from bob_sim import cli
from bob_sim.commands import run as run_command
from bob_sim.experiments.grid import MAX_POINTS, parse_axis, points
from bob_sim.ros.fleet import cli as fleet_cli
from bob_sim.scenario import Scenario, load_scenario
from bob_sim.scenario.loading import default_config, read_config
from bob_sim.scenario.model import SECTIONS, scenario_from_dict
from bob_sim.scenario.shortcuts import SHORTCUTS, add_scenario_options, overrides_from

FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SMALL = ["--agents", "10", "--k", "3", "--arena", "8", "--steps", "300"]
PRESET = read_config("evasive")
NAMES = {section: sorted(default_config()[section]) for section in SECTIONS}
DOTTED = [f"{section}.{name}" for section in SECTIONS for name in NAMES[section]]
BARE = sorted({name for names in NAMES.values() for name in names})
# a parameter whose allowed range depends on another: an error may name the dependent one
DEPENDENTS = {
    "fleet.agents": ["fleet.k", "fleet.k_fast", "fleet.fast"],
    "world.wall_margin": ["world.arena"],
    "agent.r_min": ["agent.r_max"],
}

# --- values a configuration may hold ---------------------------------------------------------------------
PLAUSIBLE = st.one_of(st.integers(-3, 60), st.floats(-2.0, 40.0), st.sampled_from([0, 1, 2, 10, 0.5, 1e-9, None]))
ODD_NUMBERS = st.one_of(
    st.integers(),
    st.floats(),  # nan and +-inf included
    st.sampled_from([2**63, INT64_MAX, -(2**63) - 1, 10**30, 10**400, -(10**400), 1e300, -0.0, 5e-324]),
)
WORDS = st.sampled_from(
    ["cap", "normalise", "evasive", "waypoint", "flee", "leaky", "strict", "straight", "synchronous",
     "sequential", "", "nan", "1e3", "yes", "14", "Cap"]
)  # fmt: skip
SCALARS = st.one_of(
    st.none(), st.booleans(), PLAUSIBLE, ODD_NUMBERS, WORDS, st.text(max_size=8), st.binary(max_size=4), st.dates()
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4) | st.integers(), inner, max_size=3),
    max_leaves=8,
)


@st.composite
def documents(draw) -> object:
    """The `evasive` preset with up to three edits: a parameter set to anything, a section or the top
    level replaced, a section dropped, an unknown key added."""
    doc: object = {key: dict(value) if isinstance(value, dict) else value for key, value in PRESET.items()}
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(["param", "param", "param", "section", "drop", "whole"]))
        if kind == "whole" or not isinstance(doc, dict):
            doc = draw(VALUES)
        elif kind == "param" and isinstance(doc.get(section := draw(st.sampled_from(SECTIONS))), dict):
            name = draw(st.sampled_from([*NAMES[section], "k", "v_max", "count"]) | st.text(max_size=6))
            doc[section][name] = draw(PLAUSIBLE | VALUES)
        elif kind == "section":
            doc[draw(st.sampled_from([*SECTIONS, "name"]) | st.text(max_size=6) | st.integers())] = draw(VALUES)
        elif kind == "drop":
            doc.pop(draw(st.sampled_from([*SECTIONS, "name"])), None)
    return doc


PRESET_TEXT = (Path(__file__).resolve().parents[1] / "src/bob_sim/config/evasive.yaml").read_text()
TOKENS = st.sampled_from(
    ["", "~", ".nan", ".inf", "-.inf", "1e400", "0x10", "0b11", "1:30", "yes", "off", "[1, 2]", "{a: 1}", "&a 1",
     "*a", "*undefined", "!!binary aGk=", "!!set {a}", "2024-13-45", "2024-01-01", "99999999999999999999999",
     "9" * 5000, "-5", "'7'", '"unterminated', "!!python/object/apply:os.system ['true']", "[" * 700,
     "{", "- 1", ": :", "\t1", "\x00", "!!float x", "<<: *a", "!!int 1.5", "@", "%TAG"]
)  # fmt: skip


@st.composite
def texts(draw) -> bytes:
    """The preset's text with a value or a character run replaced, cut short, or garbage in its place."""
    kind = draw(st.sampled_from(["value", "value", "insert", "cut", "text", "bytes"]))
    lines = PRESET_TEXT.splitlines()
    if kind == "value":
        index = draw(st.integers(0, len(lines) - 1))
        head, sep, _ = lines[index].partition(":")
        lines[index] = head + sep + " " + draw(TOKENS | st.text(max_size=12))
        return "\n".join(lines).encode()
    if kind == "insert":
        at = draw(st.integers(0, len(PRESET_TEXT)))
        return (PRESET_TEXT[:at] + draw(TOKENS | st.text(max_size=12)) + PRESET_TEXT[at:]).encode()
    if kind == "cut":
        return PRESET_TEXT[: draw(st.integers(0, len(PRESET_TEXT)))].encode()
    if kind == "text":
        return draw(st.text(max_size=200)).encode()
    return draw(st.binary(max_size=200))


# --- what must hold of whatever is accepted or refused ----------------------------------------------------
def assert_valid(scenario: Scenario) -> None:
    """The declared types and the constraints of docs/model.md hold, and the record round-trips through JSON."""
    assert isinstance(scenario, Scenario) and type(scenario.name) is str
    sections = (scenario.world, scenario.fleet, scenario.agent, scenario.targets, scenario.engine, scenario.run)
    for params in sections:
        for field in fields(params):
            value = getattr(params, field.name)
            if value is None:
                assert field.type == int | None
                continue
            assert type(value) is (int if field.type == int | None else field.type), (field.name, value)
            if type(value) is float:
                assert math.isfinite(value), field.name
            if type(value) is int:
                assert abs(value) <= INT64_MAX, field.name
    world, fleet, agent, targets, run = scenario.world, scenario.fleet, scenario.agent, scenario.targets, scenario.run
    n = fleet.agents
    assert n >= 2 and 0 <= fleet.fast <= n
    assert 1 <= fleet.k <= n - 1 and (fleet.k_fast is None or 1 <= fleet.k_fast <= n - 1)
    assert fleet.v_slow > 0 and fleet.v_fast > 0 and targets.speed > 0
    assert world.sensing_radius > 0 and 0 <= world.wall_margin < world.arena / 2
    assert agent.t_mem >= 0 and 0 < agent.r_min <= agent.r_max and agent.c >= 0 and 0 < agent.eps <= 1
    assert agent.speed_rule in ("cap", "normalise") and scenario.engine.update_order in ("synchronous", "sequential")
    assert targets.policy in ("evasive", "waypoint", "flee") and targets.counter in ("leaky", "strict")
    assert type(scenario.target_count) is int and scenario.target_count >= 1
    assert targets.t_limit >= 1 and targets.t_evade >= 1 and targets.waypoint_timeout >= 1
    assert run.steps >= 1 and run.replicas >= 1 and run.window >= 1 and 0 <= run.seed <= INT64_MAX
    assert all(isinstance(scenario.agent_params(i), AgentParams) for i in (0, n - 1))
    record = json.dumps(scenario.to_dict(), allow_nan=False)
    assert scenario_from_dict(json.loads(record)) == scenario


def assert_clear(error: ParameterError) -> None:
    """One printable line, `name=value: allowed`, of a readable length."""
    message = str(error)
    assert message.isprintable() and len(message.splitlines()) == 1 and len(message) < 1500
    assert isinstance(error.name, str) and error.name and error.allowed
    assert message.startswith(one_line(error.name) + "=")


def loads_or_refuses(load, *args) -> Scenario | None:
    """`load(*args)`: a valid Scenario, or None after a clear ParameterError; anything else fails the test."""
    try:
        scenario = load(*args)
    except ParameterError as error:
        assert_clear(error)
        return None
    assert_valid(scenario)
    return scenario


def load_bytes(content: bytes) -> Scenario | None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "fuzz.yaml"
        path.write_bytes(content)
        return loads_or_refuses(load_scenario, str(path))


# --- (a) the YAML loader ----------------------------------------------------------------------------------
@FUZZ
@given(documents())
def test_any_configuration_is_a_valid_scenario_or_a_parameter_error(doc: object) -> None:
    loads_or_refuses(scenario_from_dict, doc)


@FUZZ
@given(documents())
def test_any_yaml_file_is_a_valid_scenario_or_a_parameter_error(doc: object) -> None:
    loaded = load_bytes(yaml.safe_dump(doc, allow_unicode=True, sort_keys=False).encode())
    direct = loads_or_refuses(scenario_from_dict, doc)
    assert loaded == (None if direct is None else direct)


@FUZZ
@given(texts())
@example(b"")
@example(b"\xef\xbb\xbf" + PRESET_TEXT.encode())
@example(PRESET_TEXT.encode("utf-16"))
def test_any_file_content_is_a_valid_scenario_or_a_parameter_error(content: bytes) -> None:
    load_bytes(content)


def test_the_unedited_preset_loads() -> None:
    assert load_bytes(PRESET_TEXT.encode()) == load_scenario("evasive")
    assert load_bytes(PRESET_TEXT.encode("utf-16")) == load_scenario("evasive")


def _laughs(levels: int = 9) -> bytes:
    """A billion-laughs document: each level lists the previous one nine times (by YAML alias)."""
    seqs = ["&l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]"]
    seqs += [f"&l{i} [{', '.join([f'*l{i - 1}'] * 9)}]" for i in range(1, levels)]
    return f"world:\n  arena: [{', '.join(seqs)}]\n".encode()


@pytest.mark.parametrize(
    ("content", "says"),
    [
        (b"", "a YAML mapping of sections, not an empty document"),
        (b"- 1\n- 2\n", "a YAML mapping of sections, not a list"),
        (b"just words", "a YAML mapping of sections, not a str"),
        (b"fleet: [1, 2\n", "valid YAML (expected ',' or ']'"),
        (b"\x00\xff\xfe garbage", "valid YAML (unacceptable character"),
        (b"[" * 2000, "nested hundreds deep"),
        (b"run:\n  seed: " + b"9" * 5000 + b"\n", "valid YAML (Exceeds the limit"),
        (b"run:\n  seed: 2024-13-45\n", "valid YAML (month must be in 1..12)"),
        (b"!!python/object/apply:os.system ['true']\n", "valid YAML (could not determine a constructor"),
        (b"fleet:\n  agents: *nowhere\n", "valid YAML (found undefined alias"),
        (b"fleet: 5\n", "fleet=5: a mapping of fleet parameters"),
        (b"fleet: [[agents, 10]]\n", "fleet=[['agents', 10]]: a mapping of fleet parameters"),
        (b"fleet: false\n", "fleet=False: a mapping of fleet parameters"),
        (b"fleet:\n  agents: true\n", "fleet.agents=True: an integer >= 2"),
        (b"fleet:\n  agents: 10.5\n", "fleet.agents=10.5: an integer >= 2"),
        (b"fleet:\n  k: .nan\n", "fleet.k=nan: an integer in [1, 49]"),
        (b"world:\n  arena: .inf\n", "world.arena=inf: a finite number > 1.0"),
        (b"world:\n  arena: 1" + b"0" * 400 + b"\n", "world.arena=<an integer of 1329 bits>: a finite number"),
        (b"run:\n  steps: 100000000000000000000\n", "run.steps=100000000000000000000: an integer >= 1 that fits"),
        (b"targets:\n  count: yes\n", "targets.count=True: an integer >= 1"),
        (b"agent:\n  speed_rule: [cap]\n", "agent.speed_rule=['cap']: one of cap, normalise"),
        (b"agent:\n  k: 3\n", "agent.k=3: set per buoy type in fleet.* instead"),
        (b"name: [a]\n", "name=['a']: a string"),
        (b"1: 2\n", "1=2: a section among name, world"),
        (b"'': 2\n", "''=2: a section among name, world"),
        (b"a: &x [*x]\n", "a=[[[[...]]]]: a section among"),
        (_laughs(), "world.arena=[['lol', 'lol', 'lol', 'lol', 'lol', 'lol', ...], [['lol', "),
    ],
)
def test_malformed_files_say_what_is_wrong(content: bytes, says: str) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bad.yaml"
        path.write_bytes(content)
        with pytest.raises(ParameterError) as caught:
            load_scenario(str(path))
    assert_clear(caught.value)
    assert says in str(caught.value)


@pytest.mark.parametrize("name", ["a" * 5000, "nul\x00byte", "/", ".", "no-such-preset"])
def test_unusable_scenario_names_are_parameter_errors(name: str) -> None:
    with pytest.raises(ParameterError, match="a preset among evasive, non-evasive or a YAML file") as caught:
        read_config(name)
    assert_clear(caught.value)


def test_accepted_values_are_normalised_to_the_declared_types() -> None:
    config = {"fleet": {"agents": 10.0, "k": 3.0, "fast": 2.0}, "world": {"arena": 8}, "targets": {"count": 2.0}}
    scenario = scenario_from_dict({**config, "run": {"steps": 5.0, "seed": 1.0}})
    assert_valid(scenario)
    assert (scenario.fleet.agents, scenario.target_count, scenario.run.steps) == (10, 2, 5)
    assert type(scenario.world.arena) is float


# --- (b) and (c) the command lines ------------------------------------------------------------------------
FLAG_TEXT = st.one_of(
    st.integers(-5, 80).map(str),
    st.integers().map(str),
    st.floats().map(str),
    st.sampled_from(["nan", "-inf", "1e999", "10.0", "1_0", "0x10", " 7 ", "", "true", "-0", "9" * 5000, "--json"]),
    st.text(max_size=10),
)
SET_KEY = st.one_of(
    st.sampled_from(
        [*DOTTED, *BARE, *SHORTCUTS, "fleet.bogus", "bogus.k", "agent.k", "name", "fleet.", ".k", "a.b.c", " k "]
    ),
    st.text(max_size=8),
)
SET_VALUE = st.one_of(
    FLAG_TEXT,
    VALUES.map(lambda value: yaml.safe_dump(value, default_flow_style=True).strip()),
    st.sampled_from([".nan", ".inf", "[1, 2]", "{a: 1}", "~", "'3'", "[" * 700, "!!binary aGk=", "2024-13-45", "*x"]),
)
SET_ITEM = st.one_of(st.builds("{}={}".format, SET_KEY, SET_VALUE), st.text(max_size=10))
SCENARIO_FLAGS = [
    "--agents", "--fast", "--targets", "--k", "--k-fast", "--memory", "--arena", "--target-speed", "--steps",
    "--seed", "--replicas",
]  # fmt: skip


def arguments(flags: list[str]) -> st.SearchStrategy[list[str]]:
    """Up to three fuzzed options: a flag with any value, --set with any item, or a stray word."""
    option = st.one_of(
        st.tuples(st.sampled_from(flags), FLAG_TEXT),
        st.tuples(st.just("--scenario"), st.sampled_from(["evasive", "non-evasive"]) | st.text(max_size=10)),
        st.tuples(st.just("--set"), SET_ITEM),
        st.tuples(st.sampled_from(["--bogus", "-z", "stray", "--set"])),
    )
    return st.lists(option, max_size=3).map(lambda options: [word for words in options for word in words])


def invoke(main, argv: list[str]) -> tuple[int, str, str]:
    """Exit status, stdout and stderr of a command line run in this process."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exit_:
            code = exit_.code
    return code, out.getvalue(), err.getvalue()


def nameable(argv: list[str]) -> set[str]:
    """The names an error about `argv` may give: its flags, their keys, --set keys, and their dependents."""
    names = {"scenario"} if "--scenario" in argv else set()
    for flag, value in zip(argv, [*argv[1:], ""], strict=True):
        if flag.startswith("--"):
            names |= {flag, SHORTCUTS.get(flag[2:].replace("-", "_"), flag)}
        if flag == "--set":
            key = value.partition("=")[0].strip()
            names |= {one_line(key), *(d for d in DOTTED if key in (d, d.split(".")[1]))}
    return names | {d for name in list(names) for d in DEPENDENTS.get(name, [])}


def assert_one_line_naming(err: str, prog: str, argv: list[str]) -> None:
    """stderr is exactly one line `prog: error: ...` that names a parameter the arguments touched."""
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), err
    line = lines[0]
    prefix = next(p for p in (f"{prog}: error: ", f"{prog} run: error: ") if line.startswith(p))
    text = line[len(prefix) :]
    names = nameable(argv)
    words = {one_line(word) for word in argv}
    assert (
        any(text.startswith(f"{name}=") or text.startswith(f"argument {name}:") for name in names)
        or (text.startswith("unrecognized arguments: ") and any(w in text for w in words if w))
        or (text.startswith("ambiguous option: ") and any(w in text for w in words if w))
    ), (line, sorted(names))


class Recorder:
    """Stands in for the simulation or the fleet: the arguments are under test here, not the run (tested
    elsewhere); it keeps what it was given and returns a record of the right shape."""

    def __init__(self) -> None:
        self.scenarios: list[Scenario] = []

    def simulate(self, scenario: Scenario, engine: str = "batch", show_progress: bool = False) -> dict:
        self.scenarios.append(scenario)
        per_replica = [0.0]  # not one per replica: the fuzz asks for billions of them
        return {
            "xi": 0.0, "theta": 0.0, "xi_per_replica": per_replica, "theta_per_replica": per_replica,
            "steps": scenario.run.steps, "replicas": scenario.run.replicas, "seed": scenario.run.seed,
            "engine": engine, "config": scenario.to_dict(), "version": "under test", "series": {},
        }  # fmt: skip

    def fleet(self, scenario: Scenario, args, domain_id: int, *_ids_and_lease) -> "Recorder":
        self.scenarios.append(scenario)
        return self

    def run(self) -> int:
        return 0


@FUZZ
@given(arguments([*SCENARIO_FLAGS, "--engine"]))
@example(["--set", "a\nb=1"])
@example(["--set", "fleet.k=" + "[" * 700])
@example(["--set", "run.seed=" + "9" * 5000])
@example(["--agents", "1e999"])
def test_bob_sim_run_exits_0_or_2_with_one_line_naming_the_parameter(extra: list[str]) -> None:
    recorder = Recorder()
    with tempfile.TemporaryDirectory() as tmp, pytest.MonkeyPatch.context() as patch:
        patch.setattr(run_command, "simulate", recorder.simulate)
        out = Path(tmp) / "out"
        argv = ["run", *SMALL, *extra, "--out", str(out)]
        code, stdout, stderr = invoke(cli.main, argv)
        if code == 0:
            assert len(recorder.scenarios) == 1 and stderr == ""
            assert_valid(recorder.scenarios[0])
            assert (out / "result.json").is_file()
        else:
            assert code == 2 and stdout == "" and not recorder.scenarios
            assert_one_line_naming(stderr, "bob-sim", argv)
            assert not out.exists()


FLEET_FLAGS = [*SCENARIO_FLAGS, "--mode", "--rate", "--domain-id", "--timeout", "--agents-per-process"]


@FUZZ
@given(arguments(FLEET_FLAGS))
@example(["--rate", "nan"])
@example(["--timeout", "-1"])
@example(["--domain-id", "233"])
@example(["--agents-per-process", "-2"])
def test_bob_fleet_refuses_bad_arguments_before_starting_anything(extra: list[str]) -> None:
    recorder = Recorder()
    with tempfile.TemporaryDirectory() as tmp, pytest.MonkeyPatch.context() as patch:
        patch.setattr(fleet_cli, "FleetRun", recorder.fleet)  # no fleet starts, whatever the arguments
        out = Path(tmp) / "out"
        argv = [*SMALL, *extra, "--out", str(out)]
        code, stdout, stderr = invoke(fleet_cli.main, argv)
        if code == 0:
            assert len(recorder.scenarios) == 1
            assert_valid(recorder.scenarios[0])
        else:
            assert code == 2 and stdout == "" and not recorder.scenarios
            assert_one_line_naming(stderr, "bob-fleet", argv)
            assert not out.exists()


def test_set_keys_become_section_names_and_the_last_one_wins() -> None:
    parser = argparse.ArgumentParser()
    add_scenario_options(parser)
    args = parser.parse_args(["--replicas", "2", "--set", "replicas=3", "--set", "arena=1e1", "--set", "k_fast=~"])
    assert overrides_from(args) == {"run.replicas": 3, "world.arena": 10.0, "fleet.k_fast": None}


def test_parameter_errors_print_on_one_line() -> None:
    assert str(ParameterError("a\nb", "c\u2028d", "x\ty")) == "a\\nb='c\\u2028d': x\\ty"
    assert str(ParameterError("n", list(range(10**6)), "short")) == "n=[0, 1, 2, 3, 4, 5, ...]: short"


# --- the sweep's --grid parser ----------------------------------------------------------------------------
GRID_KEY = st.one_of(
    st.sampled_from([*DOTTED, *BARE, *SHORTCUTS, "k-fast", "target-speed", "bogus"]), st.text(max_size=6)
)
RANGE_PART = st.one_of(
    st.integers(-5, 60).map(str), st.integers().map(str), st.sampled_from(["", " ", "x", "1.5", "9" * 5000, "-0"])
)
GRID_VALUES = st.one_of(
    st.lists(RANGE_PART, min_size=1, max_size=4).map(":".join),
    st.lists(SET_VALUE.filter(lambda v: "," not in v), max_size=4).map(",".join),
    st.text(max_size=10),
)
GRID_SPEC = st.one_of(st.builds("{}={}".format, GRID_KEY, GRID_VALUES), st.text(max_size=12))


@FUZZ
@given(st.lists(GRID_SPEC, min_size=1, max_size=3))
@example(["k=0:10000000000000000000000"])
@example(["k=1:400", "fast=0:400"])
@example(["k=,,"])
@example(["k=" + "[" * 700])
def test_grid_specs_parse_to_bounded_axes_or_a_parameter_error(specs: list[str]) -> None:
    axes = []
    for spec in specs:
        try:
            key, values = parse_axis(spec)
        except ParameterError as error:
            assert_clear(error)
            return
        assert key.split(".", 1)[0] in SECTIONS and 1 <= len(values) <= MAX_POINTS
        axes.append((key, values))
    try:
        grid = points(axes)
    except ParameterError as error:
        assert_clear(error)
        return
    assert len(grid) == math.prod(len(values) for _, values in axes) <= MAX_POINTS
    assert all(list(point) == [key for key, _ in axes] for point in grid)
