#!/usr/bin/env python3
"""Paired whole-process timing: each of N rounds runs every command once, in turn; prints the
median wall and CPU (user + sys) with their range, and the real-time factor for SIM_S simulated
seconds. Usage: paired_runs.py N SIM_S "COMMAND" ... (bench/whole_process.sh)."""
import os, statistics, subprocess, sys, time

def run(cmd):
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    _, status, ru = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    if status != 0: sys.exit(f"failed: {cmd}")
    return wall, ru.ru_utime + ru.ru_stime

def main():
    n = int(sys.argv[1]); sim_s = float(sys.argv[2])
    cmds = [c.split() for c in sys.argv[3:]]
    walls = [[] for _ in cmds]; cpus = [[] for _ in cmds]
    for _ in range(n):
        for i, c in enumerate(cmds):
            w, u = run(c); walls[i].append(w); cpus[i].append(u)
    for i, c in enumerate(cmds):
        w = sorted(walls[i]); u = sorted(cpus[i])
        mw = statistics.median(w); mu = statistics.median(u)
        print(f"{' '.join(c)}\n  wall median {mw*1e3:.1f} ms [{w[0]*1e3:.1f}..{w[-1]*1e3:.1f}]"
              f" -> {sim_s/mw:.1f}x real time; cpu median {mu*1e3:.1f} ms [{u[0]*1e3:.1f}..{u[-1]*1e3:.1f}]")
main()
