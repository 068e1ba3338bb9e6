#!/usr/bin/env python3
"""Summarise sphdem benchmark logs (runs with -log_view): throughput, memory, phases, speed-up."""
import re
import sys

TARGET_PS = 140000.0   # DualSPHysics 5.4, setting (b), 2 cores (shared/bench/README.md)
TARGET_MEM = 250.0     # bytes per particle (issue 2)


def parse(path):
    txt = open(path).read()
    r = {}
    m = re.search(r"Scene: .*\((\d+) in all\)", txt)
    r["N"] = int(m.group(1))
    m = re.search(r"Run: (\d+) steps, .* ([\d.]+) s wall in the loop; ([\d.e+]+) particle-steps/s, ([\d.e+]+) pair interactions/s", txt)
    r["steps"], r["wall"], r["ps"], r["pairs"] = int(m.group(1)), float(m.group(2)), float(m.group(3)), float(m.group(4))
    m = re.search(r"Memory: peak resident ([\d.]+) MB over all ranks \((\d+) bytes/particle\); ([\d.]+) MB above start-up \((\d+) bytes/particle\)", txt)
    r["mem_tot"], r["bpp_tot"], r["mem_run"], r["bpp_run"] = float(m.group(1)), int(m.group(2)), float(m.group(3)), int(m.group(4))
    m = re.search(r"Time \(sec\):\s+([\d.e+]+)", txt)
    r["total"] = float(m.group(1)) if m else None
    ev = {}
    for line in txt.splitlines():
        m = re.match(r"^(Sph\w+)\s+(\d+)\s+[\d.]+\s+([\d.e+-]+)", line)
        if m:
            ev[m.group(1)] = float(m.group(3))
    r["events"] = ev
    return r


def main():
    runs = [parse(p) for p in sys.argv[1:]]
    for np_, r in zip((1, 2), runs):
        print(f"--- {np_} rank(s): {r['N']} particles, {r['steps']} steps, {r['wall']:.2f} s in the loop")
        print(f"  particle-steps/s      {r['ps']:12.4g}   (per force evaluation {2 * r['ps']:.4g})")
        print(f"  pair interactions/s   {r['pairs']:12.4g}   ({r['pairs'] / r['ps'] / 2:.1f} pairs per particle per evaluation, each pair once)")
        print(f"  peak memory           {r['mem_tot']:8.1f} MB total = {r['bpp_tot']} B/particle; above start-up {r['mem_run']:.1f} MB = {r['bpp_run']} B/particle")
        loop = r["wall"]
        print("  share of the loop time per phase (max over ranks):")
        for k, t in sorted(r["events"].items(), key=lambda kv: -kv[1]):
            if k == "SphSetup":
                continue
            print(f"    {k:16s} {t:8.3f} s  {100 * t / loop:5.1f} %")
    if len(runs) == 2:
        s = runs[1]["ps"] / runs[0]["ps"]
        print(f"--- speed-up 1 -> 2 ranks: {s:.2f} (parallel efficiency {50 * s:.0f} %)")
        ps = runs[1]["ps"]
        print(f"--- target: > {TARGET_PS:.0f} particle-steps/s on 2 ranks: {ps:.4g} ({ps / TARGET_PS:.2f} x DualSPHysics 5.4) -> {'PASS' if ps > TARGET_PS else 'FAIL'}")
        b = runs[1]["bpp_run"]
        print(f"--- target: <= {TARGET_MEM:.0f} bytes/particle (peak above start-up, 2 ranks): {b} -> {'PASS' if b <= TARGET_MEM else 'FAIL'}"
              f"; whole process incl. MPI/PETSc libraries: {runs[1]['bpp_tot']} B/particle")


if __name__ == "__main__":
    main()
