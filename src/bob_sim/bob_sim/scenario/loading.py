"""Scenario presets (YAML installed with bob_sim), user YAML files, and dotted-key overrides."""

import contextlib
import sys
from collections.abc import Mapping
from pathlib import Path

import yaml

from bob_interfaces.validation import ParameterError
from bob_sim.scenario.model import SECTIONS, Scenario, scenario_from_dict

PACKAGE = "bob_sim"
# What a malformed document can make yaml.safe_load raise: its own errors, a constructor's ValueError
# (a date like 2024-13-45, an int past Python's digit limit) and RecursionError (deeply nested flow).
YAML_FAILURES = (yaml.YAMLError, ValueError, RecursionError)


def config_dirs() -> list[Path]:
    """Where presets may live: the colcon/pip share directory, then the source tree."""
    dirs = [Path(sys.prefix) / "share" / PACKAGE / "config"]
    with contextlib.suppress(ImportError, LookupError, OSError):  # no ament index: pip install
        from ament_index_python.packages import get_package_share_directory

        dirs.insert(0, Path(get_package_share_directory(PACKAGE)) / "config")
    dirs.append(Path(__file__).resolve().parents[2] / "config")
    return [d for d in dirs if d.is_dir()]


def preset_names() -> list[str]:
    """The names of the installed presets."""
    return sorted({p.stem for d in config_dirs() for p in d.glob("*.yaml")})


def read_config(name_or_file: str) -> dict:
    """The nested configuration of a preset name or a YAML file path."""
    path = _find(name_or_file)
    try:
        text = path.read_bytes()
    except OSError as error:
        raise ParameterError("scenario", str(path), f"a readable YAML file ({error.strerror})") from None
    try:
        config = yaml.safe_load(text)  # bytes: yaml checks the encoding and rejects unprintable characters
    except RecursionError:
        raise ParameterError("scenario", str(path), "a YAML file, not one nested hundreds deep") from None
    except YAML_FAILURES as error:
        raise ParameterError("scenario", str(path), f"valid YAML ({_problem(error)})") from None
    if not isinstance(config, dict):
        found = "an empty document" if config is None else f"a {type(config).__name__}"
        raise ParameterError("scenario", str(path), f"a YAML mapping of sections, not {found}")
    return config


def _problem(error: Exception) -> str:
    """What is wrong with a YAML document and where, in one short line."""
    text = str(error)
    if isinstance(error, yaml.MarkedYAMLError) and error.problem and error.problem_mark:
        mark = error.problem_mark
        text = f"{error.problem}, line {mark.line + 1}, column {mark.column + 1}"
    text = " ".join(text.split())
    return text if len(text) <= 200 else text[:197] + "..."


def _find(name_or_file: str) -> Path:
    """The YAML file a --scenario value names: an existing file, else an installed preset."""
    candidates = [Path(name_or_file)] + [d / f"{name_or_file}.yaml" for d in config_dirs()]
    for path in candidates:
        with contextlib.suppress(OSError):  # a name too long for the file system is simply no file
            if path.is_file():
                return path
    raise ParameterError("scenario", name_or_file, "a preset among " + ", ".join(preset_names()) + " or a YAML file")


def apply_overrides(config: Mapping, overrides: dict[str, object]) -> dict:
    """A copy of `config` with `section.name` (or an unambiguous bare `name`) keys set."""
    result = {key: dict(value) if isinstance(value, Mapping) else value for key, value in config.items()}
    for key, value in overrides.items():
        section, name = resolve_key(key, value)
        if result.get(section) is None:
            result[section] = {}
        if not isinstance(result[section], dict):
            raise ParameterError(section, result[section], f"a mapping of {section} parameters (name: value)")
        result[section][name] = value
    return result


def resolve_key(key: str, value: object) -> tuple[str, str]:
    """Split `section.name`, or find the one section that holds a bare `name`."""
    defaults = default_config()
    if "." in key:
        section, name = key.split(".", 1)
        if section in SECTIONS and name and name.strip() == name:
            return section, name  # the name is checked with the section's parameters
    else:
        owners = [section for section in SECTIONS if key in defaults[section]]
        if len(owners) == 1:
            return owners[0], key
        if owners:
            raise ParameterError(key, value, "ambiguous, say one of " + ", ".join(f"{o}.{key}" for o in owners))
    known = sorted(f"{section}.{name}" for section in SECTIONS for name in defaults[section])
    raise ParameterError(key, value, "a parameter among " + ", ".join(known))


def default_config() -> dict:
    """The nested configuration of an all-defaults scenario."""
    return scenario_from_dict({}).to_dict()


def parse_value(text: str) -> object:
    """A `--set` value: a YAML scalar (integer, true/false, null), a number (1e3, nan), else the string."""
    try:
        value = yaml.safe_load(text)
    except YAML_FAILURES:
        return text
    if isinstance(value, str):
        with contextlib.suppress(ValueError):
            return float(text)  # unquoted forms YAML 1.1 reads as strings: 1e3, nan, inf
    return value


def load_scenario(name_or_file: str = "evasive", overrides: dict[str, object] | None = None) -> Scenario:
    """The validated Scenario of a preset or file with overrides applied."""
    return scenario_from_dict(apply_overrides(read_config(name_or_file), overrides or {}))
