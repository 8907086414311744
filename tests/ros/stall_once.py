"""A process that stalls at its first start and runs its real command at the next: a node process
blocked for ever at start-up (as one was, inside Fast DDS on an unborn port), then started again.

    python tests/ros/stall_once.py MARKER COMMAND...
"""

import os
import sys
import time
from pathlib import Path

if __name__ == "__main__":
    marker, command = Path(sys.argv[1]), sys.argv[2:]
    if not marker.exists():
        marker.touch()
        while True:
            time.sleep(60)
    os.execv(command[0], command)
