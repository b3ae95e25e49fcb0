#!/usr/bin/python3
"""Runs a command and prints "WALL_S CPU_S": its wall time and the CPU time (user + system) of
it and every descendant, which may sit in other process groups (Chromium's helpers): the
descendants are found by walking /proc every 0.2 s and each one's last seen time is kept. A
process's own time is counted (not its reaped children's, which are counted themselves), up to
its last sample: a process that lives less than 0.2 s may be missed; the browser's processes
live the whole run.
The command's standard output is discarded, its standard error passed on."""
import os
import subprocess
import sys
import time

TICK = os.sysconf("SC_CLK_TCK")


def table():
    """pid -> (ppid, cpu seconds) for every process."""
    out = {}
    for name in os.listdir("/proc"):
        if not name.isdigit():
            continue
        try:
            text = open(f"/proc/{name}/stat").read()
        except OSError:
            continue
        fields = text[text.rfind(")") + 2:].split()
        out[int(name)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / TICK)
    return out


def main():
    start = time.monotonic()
    child = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL)
    seen = {}
    while child.poll() is None:
        procs = table()
        family = {child.pid}
        grew = True
        while grew:
            grew = False
            for pid, (ppid, _) in procs.items():
                if ppid in family and pid not in family:
                    family.add(pid)
                    grew = True
        for pid in family:
            if pid in procs:
                seen[pid] = procs[pid][1]
        time.sleep(0.2)
    wall = time.monotonic() - start
    print(f"{wall:.2f} {sum(seen.values()):.2f}")
    sys.exit(child.returncode)


if __name__ == "__main__":
    main()
