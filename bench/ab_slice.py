#!/usr/bin/env python3
"""Time-sliced paired A/B of two sfsreport builds on a preset's own drive.

    bench/ab_slice.py BIN_A BIN_B RUN [ROUNDS=4] [DRIVE=4] [--slice=0.2] [--cpu=1]

In each round A and B resume the same settled packing (RUN/checkpoints/settled.ckpt, from a
finished `sfsreport build`) for DRIVE t0 of driving with the sampler, on one thread each and
pinned to the same core, and take turns on it: every SLICE seconds the running one is stopped
(SIGSTOP) and the other continued. The machine's slow minutes therefore fall on both alike,
where consecutive runs (bench/ab_drive.sh) see them one at a time. Each build's cost is the CPU
time it used (rusage: the same work, so B/A speed = A's seconds over B's). The round's first
build alternates. Run it with the machine to itself; the other core stays idle.

On this project's machine, in an hour where consecutive 20-second drives of one build swung
from 0.64 to 1.57 of each other, A against A here gave 0.97 to 1.012 per round
(bench/README.md).
"""
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time


def usage(message):
    print(f"{sys.argv[0]}: {message}\nusage: {sys.argv[0]} BIN_A BIN_B RUN [ROUNDS] [DRIVE t0] [--slice=S] [--cpu=N]",
          file=sys.stderr)
    sys.exit(2)


def parse():
    options = {"slice": 0.2, "cpu": "1"}
    positional = []
    for arg in sys.argv[1:]:
        if arg.startswith("--slice="):
            options["slice"] = float(arg.split("=", 1)[1])
        elif arg.startswith("--cpu="):
            options["cpu"] = arg.split("=", 1)[1]
        elif arg.startswith("--"):
            usage(f"unknown option {arg}")
        else:
            positional.append(arg)
    if not 3 <= len(positional) <= 5:
        usage("expected BIN_A BIN_B RUN [ROUNDS] [DRIVE]")
    a, b, run = positional[:3]
    rounds = int(positional[3]) if len(positional) > 3 else 4
    drive = positional[4] if len(positional) > 4 else "4"
    for binary in (a, b):
        if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
            usage(f"not an executable: {binary}")
    for need in ("checkpoints/settled.ckpt", "preset.json", "run.log"):
        if not os.path.isfile(os.path.join(run, need)):
            usage(f"{run} has no {need} (a finished build)")
    if rounds < 1 or options["slice"] <= 0:
        usage("ROUNDS must be at least 1 and --slice positive")
    return a, b, run, rounds, drive, options


def start(binary, run, folder, drive, cpu):
    """A drive of `binary` from RUN's settled packing in a fresh folder, stopped at once."""
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(os.path.join(folder, "checkpoints"))
    shutil.copy(os.path.join(run, "checkpoints", "settled.ckpt"), os.path.join(folder, "checkpoints"))
    for name in ("run.log", "preset.json"):
        shutil.copy(os.path.join(run, name), folder)
    p = subprocess.Popen(["taskset", "-c", cpu, binary, "--quiet", "-j", "1", "simulate",
                          "-p", os.path.join(run, "preset.json"), "-o", folder, "--resume",
                          "--set", f"run.duration={drive}", "--set", "sampling.t_start=0",
                          "--set", f"sampling.t_end={drive}", "--set", "run.checkpoint_every=100000000"])
    os.kill(p.pid, signal.SIGSTOP)
    os.waitpid(p.pid, os.WUNTRACED)
    return p


def one_round(builds, run, drive, options, scratch):
    """Runs the builds in turns of options['slice'] seconds; returns each one's CPU seconds."""
    procs = {tag: start(binary, run, os.path.join(scratch, tag), drive, options["cpu"]) for tag, binary in builds}
    cpu_seconds = {}
    alive = [tag for tag, _ in builds]
    turn = 0
    while alive:
        tag = alive[turn % len(alive)]
        pid = procs[tag].pid
        os.kill(pid, signal.SIGCONT)
        time.sleep(options["slice"])
        os.kill(pid, signal.SIGSTOP)  # ignored once it has exited
        _, status, usage_of = os.wait4(pid, os.WUNTRACED)  # its stop, or its exit
        if os.WIFSTOPPED(status):
            turn += 1
            continue
        if not os.WIFEXITED(status) or os.WEXITSTATUS(status) != 0:
            for other in alive:
                if other != tag:
                    procs[other].kill()
            sys.exit(f"{sys.argv[0]}: build {tag} failed (status {status})")
        cpu_seconds[tag] = usage_of.ru_utime + usage_of.ru_stime
        alive.remove(tag)
    return cpu_seconds


def main():
    a, b, run, rounds, drive, options = parse()
    print(f"A: {a}\nB: {b}")
    print(f"drive: {run}, {drive} t0 from its settled packing, 1 thread each on cpu {options['cpu']}, "
          f"turns of {options['slice']} s, {rounds} rounds")
    print(f"{'round':<6} {'A [s]':>9} {'B [s]':>9} {'speed B/A':>10}")
    logs = []
    with tempfile.TemporaryDirectory() as scratch:
        for r in range(rounds):
            builds = [("A", a), ("B", b)] if r % 2 == 0 else [("B", b), ("A", a)]
            cpu = one_round(builds, run, drive, options, scratch)
            speed = cpu["A"] / cpu["B"]
            logs.append(math.log(speed))
            print(f"{r + 1:<6} {cpu['A']:>9.2f} {cpu['B']:>9.2f} {speed:>10.4f}", flush=True)
    print(f"geometric mean of speed B/A over {rounds} rounds: {math.exp(sum(logs) / len(logs)):.4f}")


if __name__ == "__main__":
    main()
