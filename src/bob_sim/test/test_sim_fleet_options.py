"""The watching and recording options of bob-fleet (bob_sim.ros.fleet.options) and `bob-sim view`'s refusals."""

import argparse
import socket
from pathlib import Path

import pytest

from bob_interfaces.validation import ParameterError
from bob_sim.cli import main
from bob_sim.ros.fleet import options


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    options.add_options(parser)
    return parser.parse_args(argv)


def test_view_takes_an_optional_port_and_storage_a_known_plugin() -> None:
    assert (parse().view, parse("--view").view, parse("--view", "8123").view) == (None, 0, 8123)
    assert (parse().storage, parse("--storage", "mcap").storage) == ("sqlite3", "mcap")
    assert options.recorder_parameters(parse("--storage", "mcap")) == {"storage": "mcap"}
    with pytest.raises(SystemExit):
        parse("--storage", "zip")


def test_a_port_out_of_range_or_in_use_is_refused_before_the_run() -> None:
    options.check_options(parse("--view"))  # a free one: fine
    with pytest.raises(ParameterError, match="--view"):
        options.check_options(parse("--view", "70000"))
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        with pytest.raises(ParameterError, match="a free TCP port"):
            options.check_options(parse("--view", str(taken.getsockname()[1])))


@pytest.mark.parametrize(
    ("argv", "named"),
    [(["view", "{tmp}/nothing"], "BAG="), (["view", "{tmp}", "--rate", "0"], "--rate="),
     (["view", "{tmp}", "--port", "-1"], "--port=")],
)  # fmt: skip
def test_bob_sim_view_refuses_bad_input_in_one_line(tmp_path: Path, capsys, argv: list[str], named: str) -> None:
    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and named in err[0]
