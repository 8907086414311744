"""A process that stalls at its first start and runs its real command at the next: a node process
blocked for ever at start-up, then started again. With `--holding FILE` it stalls holding FILE open,
created empty and dated an hour back: a process waiting in Fast DDS for an unborn port.

    python tests/ros/stall_once.py MARKER [--holding FILE] COMMAND...
"""

import os
import sys
import time
from pathlib import Path

if __name__ == "__main__":
    marker, command = Path(sys.argv[1]), sys.argv[2:]
    held = None
    if command[0] == "--holding":
        held, command = Path(command[1]), command[2:]
    if not marker.exists():
        marker.touch()
        if held is not None:
            handle = held.open("w")  # held open until the process is killed
            os.utime(held, (time.time() - 3600, time.time() - 3600))
        while True:
            time.sleep(60)
    os.execv(command[0], command)
