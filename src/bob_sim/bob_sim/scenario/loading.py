"""Scenario presets (YAML installed with bob_sim), user YAML files, and dotted-key overrides."""

import contextlib
import copy
import sys
from pathlib import Path

import yaml

from bob_interfaces.validation import ParameterError
from bob_sim.scenario.model import Scenario, scenario_from_dict

PACKAGE = "bob_sim"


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
    path = Path(name_or_file)
    if not path.is_file():
        found = [d / f"{name_or_file}.yaml" for d in config_dirs() if (d / f"{name_or_file}.yaml").is_file()]
        if not found:
            raise ParameterError(
                "scenario", name_or_file, "a preset among " + ", ".join(preset_names()) + " or a YAML file"
            )
        path = found[0]
    try:
        config = yaml.safe_load(path.read_text())
    except yaml.YAMLError as error:
        raise ParameterError("scenario", str(path), f"valid YAML ({error})".replace("\n", " ")) from None
    if not isinstance(config, dict):
        raise ParameterError("scenario", str(path), "a YAML mapping of sections")
    return config


def apply_overrides(config: dict, overrides: dict[str, object]) -> dict:
    """A copy of `config` with `section.name` (or an unambiguous bare `name`) keys set."""
    result = copy.deepcopy(config)
    for key, value in overrides.items():
        section, name = resolve_key(key, value)
        section_values = result.setdefault(section, {})
        if not isinstance(section_values, dict):
            raise ParameterError(section, section_values, "a mapping of parameters")
        section_values[name] = value
    return result


def resolve_key(key: str, value: object) -> tuple[str, str]:
    """Split `section.name`, or find the one section that holds a bare `name`."""
    if "." in key:
        section, name = key.split(".", 1)
        return section, name
    defaults = default_config()
    owners = [section for section, values in defaults.items() if isinstance(values, dict) and key in values]
    if len(owners) == 1:
        return owners[0], key
    if owners:
        raise ParameterError(key, value, "ambiguous, say one of " + ", ".join(f"{o}.{key}" for o in owners))
    known = sorted(f"{s}.{n}" for s, v in defaults.items() if isinstance(v, dict) for n in v)
    raise ParameterError(key, value, "a parameter among " + ", ".join(known))


def default_config() -> dict:
    """The nested configuration of an all-defaults scenario."""
    return scenario_from_dict({}).to_dict()


def parse_value(text: str) -> object:
    """A `--set` value: YAML scalars (numbers, true/false, null), else the plain string."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def load_scenario(name_or_file: str = "evasive", overrides: dict[str, object] | None = None) -> Scenario:
    """The validated Scenario of a preset or file with overrides applied."""
    return scenario_from_dict(apply_overrides(read_config(name_or_file), overrides or {}))
