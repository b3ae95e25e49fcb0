#!/usr/bin/python3
"""Runs a command and prints "WALL_S CPU_S": its wall time and the CPU time (user + system) of
it and every descendant, which may sit in other process groups (Chromium's helpers): the
descendants are found by walking /proc every 0.2 s and each one's last seen time is kept. A
process's own time is counted (not its reaped children's, which are counted themselves), up to
its last sample: a process that lives less than 0.2 s may be missed; the browser's processes
live the whole run.
The command's standard output is discarded, its standard error passed on. With
PROC_CPU_BREAKDOWN=1 the CPU seconds per process name go to standard error."""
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
        comm = text[text.find("(") + 1:text.rfind(")")]
        out[int(name)] = (int(fields[1]), (int(fields[11]) + int(fields[12])) / TICK, comm)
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
            for pid, (ppid, _, _) in procs.items():
                if ppid in family and pid not in family:
                    family.add(pid)
                    grew = True
        for pid in family:
            if pid in procs:
                seen[pid] = procs[pid][1:]
        time.sleep(0.2)
    wall = time.monotonic() - start
    print(f"{wall:.2f} {sum(cpu for cpu, _ in seen.values()):.2f}")
    if os.environ.get("PROC_CPU_BREAKDOWN"):
        by_name = {}
        for cpu, comm in seen.values():
            by_name[comm] = by_name.get(comm, 0.0) + cpu
        print(" ".join(f"{k}={v:.2f}" for k, v in sorted(by_name.items(), key=lambda x: -x[1])),
              file=sys.stderr)
    sys.exit(child.returncode)


if __name__ == "__main__":
    main()
