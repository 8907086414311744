"""bob-fleet's options (bob_sim.ros.fleet.options): one table gives the parser, the checks and the launch
arguments; and `bob-sim view`'s refusals."""

import argparse
import socket
from pathlib import Path

import pytest

from bob_interfaces.validation import ParameterError
from bob_sim.cli import main
from bob_sim.ros.fleet import options
from bob_sim.ros.fleet.options import FleetOptions


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    options.add_arguments(parser)
    return parser.parse_args(argv)


def typed(*argv: str) -> FleetOptions:
    return options.from_args(parse(*argv))


def test_the_parser_takes_every_option_of_the_table_with_its_default() -> None:
    assert vars(parse()) == {name: spec.default for name, spec in options.OPTIONS.items()}
    assert typed() == FleetOptions()
    assert typed("--rate", "2.5", "--restart", "--namespace", "fleet_a").namespace == "/fleet_a"
    assert typed("--mode", "realtime", "--rate", "4").world_settings().rate == 4.0


def test_an_option_out_of_its_range_is_refused_naming_the_option_and_the_allowed_values() -> None:
    for argv, named in ((["--rate", "0"], "--rate=0.0: a finite number in [0.001, 10000.0]"),
                        (["--max-restarts", "-1"], "--max-restarts=-1: an integer >= 0"),
                        (["--spawn-gap", "11"], "--spawn-gap=11.0"), (["--domain-id", "300"], "--domain-id=300"),
                        (["--namespace", "9x"], "--namespace='9x'")):  # fmt: skip
        with pytest.raises(ParameterError) as raised:
            typed(*argv)
        assert str(raised.value).startswith(named), raised.value


def test_launch_arguments_become_bob_fleet_arguments_and_empty_ones_none() -> None:
    assert options.launch_argv("mode", "") == [] and options.launch_argv("mode", "realtime") == ["--mode", "realtime"]
    assert options.launch_argv("record_trajectory", "true") == ["--record-trajectory"]
    assert options.launch_argv("record_trajectory", "false") == []


def test_view_takes_an_optional_port_and_storage_a_known_plugin() -> None:
    assert (parse().view, parse("--view").view, parse("--view", "8123").view) == (None, 0, 8123)
    assert (parse().storage, parse("--storage", "mcap").storage) == ("sqlite3", "mcap")
    assert typed("--storage", "mcap").recorder_parameters() == {"storage": "mcap"}
    with pytest.raises(SystemExit):
        parse("--storage", "zip")


def test_a_port_out_of_range_or_in_use_is_refused_before_the_run() -> None:
    options.check_environment(typed("--view"))  # a free one: fine
    with pytest.raises(ParameterError, match="--view"):
        typed("--view", "70000")
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        with pytest.raises(ParameterError, match="a free TCP port"):
            options.check_environment(typed("--view", str(taken.getsockname()[1])))


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["view", "{tmp}/nothing"], "BAG="), (["view", "{tmp}", "--rate", "0"], "--rate="),
     (["view", "{tmp}", "--port", "-1"], "--port=")],
)  # fmt: skip
def test_bob_sim_view_refuses_bad_input_in_one_line(tmp_path: Path, capsys, argv: list[str], named: str) -> None:
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]
