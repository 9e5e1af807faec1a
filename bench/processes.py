"""A running server's process tree, read from /proc: who is who, memory and CPU time.

The web process starts multiprocessing's resource tracker and its fork server; the render
workers (the active one and the warm spare) are the fork server's children, not the web
process's.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

TICKS = os.sysconf("SC_CLK_TCK")


def _stat_fields(pid: int) -> list[str]:
    # The command name is in parentheses and may hold spaces: split after its last ")".
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def descendants(pid: int) -> list[int]:
    """``pid``'s children, their children, … (not ``pid`` itself)."""
    parents: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                parents.setdefault(int(_stat_fields(int(entry.name))[1]), []).append(
                    int(entry.name)
                )
            except (OSError, IndexError):
                continue
    out, todo = [], [pid]
    while todo:
        for child in sorted(parents.get(todo.pop(0), [])):
            out.append(child)
            todo.append(child)
    return out


def cpu_ms(pid: int) -> float:
    """User + system CPU time the process has used (all its threads), in ms."""
    fields = _stat_fields(pid)
    return (int(fields[11]) + int(fields[12])) * 1000.0 / TICKS


@dataclass(frozen=True)
class Memory:
    pss: float  # MiB: resident pages, each shared page split among the processes mapping it
    pss_anon: float  # MiB of that in anonymous memory (heaps, Python objects, GL buffers)
    rss: float  # MiB resident, shared pages counted whole
    hwm: float  # MiB, the peak RSS (VmHWM)


def memory(pid: int) -> Memory:
    rollup: dict[str, int] = {}
    for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines()[1:]:
        key, value = line.split(":", 1)
        rollup[key] = int(value.split()[0])
    hwm = 0
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            hwm = int(line.split()[1])
    return Memory(rollup["Pss"] / 1024, rollup["Pss_Anon"] / 1024, rollup["Rss"] / 1024, hwm / 1024)


def roles(server_pid: int, active_pid: int | None) -> dict[str, int]:
    """Each process of the server by what it does: 'web', 'resource tracker', 'fork server',
    'active worker', 'spare worker' (a second spare, were there one, gets '#2')."""
    out = {"web": server_pid}
    for pid in descendants(server_pid):
        try:
            cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
            parent = int(_stat_fields(pid)[1])
        except OSError:
            continue
        if b"resource_tracker" in cmdline:
            role = "resource tracker"
        elif pid == active_pid:
            role = "active worker"
        elif parent == server_pid:  # spawned or (toonlab serve) forked; workers are its children
            role = "fork server"
        else:
            role = "spare worker"
        name, n = role, 2
        while name in out:
            name, n = f"{role} #{n}", n + 1
        out[name] = pid
    return out
