"""Write the parameter tables of the docs from the parameters' one source of facts.

    .venv/bin/python scripts/parameter_tables.py          # rewrite the tables in place
    .venv/bin/python scripts/parameter_tables.py --check  # exit 1 if a table is out of date

Each table sits between `<!-- parameters: NAME -->` and `<!-- end parameters -->` in its document.
"""

import argparse
import dataclasses
import re
import sys
from pathlib import Path

from bob_agent.params import PEER_FIELDS
from bob_agent.ros.node import PARAMETERS as AGENT
from bob_buoy.ros.drive_bridge import PARAMETERS as DRIVE_BRIDGE
from bob_buoy.ros.gate_node import PARAMETERS as GATE
from bob_buoy.ros.gps_bridge import PARAMETERS as GPS_BRIDGE
from bob_buoy.ros.sensor_bridge import PARAMETERS as SENSOR_BRIDGE
from bob_interfaces.params import markdown_table, params_of
from bob_sim.scenario import Scenario
from bob_sim.scenario.model import SECTIONS

ROOT = Path(__file__).resolve().parents[1]
DEPLOY = ROOT / "docs" / "DEPLOY.md"
PER_BUOY = {"agent": ("k", "v_max", *PEER_FIELDS)}  # set per buoy from fleet.*, not keys of a scenario file
SECTION_TYPES = {f.name: f.type for f in dataclasses.fields(Scenario)}
BUOY = {"bob-agent": AGENT, "bob-gps-bridge": GPS_BRIDGE, "bob-sensor-bridge": SENSOR_BRIDGE,
        "bob-drive-bridge": DRIVE_BRIDGE, "bob-gate": GATE}  # fmt: skip
TABLES = {(DEPLOY, name): specs for name, specs in BUOY.items()} | {
    (ROOT / "docs" / "model.md", section): {
        name: spec for name, spec in params_of(SECTION_TYPES[section]).items() if name not in PER_BUOY.get(section, ())
    }
    for section in SECTIONS
}
BLOCK = "<!-- parameters: {name} -->\n(.*?)<!-- end parameters -->"


def rewritten(text: str, name: str, table: str) -> str:
    pattern = re.compile(BLOCK.format(name=re.escape(name)), re.S)
    if not pattern.search(text):
        raise SystemExit(f"parameter_tables: no block '<!-- parameters: {name} -->' found")
    return pattern.sub(lambda _: f"<!-- parameters: {name} -->\n{table}<!-- end parameters -->", text)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check that the tables are up to date")
    check = parser.parse_args().check
    stale = []
    for (path, name), specs in TABLES.items():
        text = path.read_text()
        new = rewritten(text, name, markdown_table(specs))
        if new != text:
            stale.append(str(path.relative_to(ROOT)))
            if not check:
                path.write_text(new)
    if check and stale:
        print(f"parameter_tables: out of date: {', '.join(stale)} (run scripts/parameter_tables.py)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
