#!/usr/bin/env python3
"""Time-sliced paired A/B of two sfsreport builds on a preset's own drive.

    bench/ab_slice.py BIN_A BIN_B RUN [ROUNDS=4, even] [DRIVE=4] [--slice=0.2] [--cpu=1] [--threads=1]

In each round A and B resume the same settled packing (RUN/checkpoints/settled.ckpt, from a
finished `sfsreport build`) for DRIVE t0 of driving with the sampler, on one thread each and
pinned to the same core, and take turns on it: every SLICE seconds the running one is stopped
(SIGSTOP) and the other continued. The machine's slow minutes therefore fall on both alike,
where consecutive runs (bench/ab_drive.sh) see them one at a time. Each build's cost is the CPU
time it used (rusage: the same work, so B/A speed = A's seconds over B's). The round's first
build alternates. Run it with the machine to itself; the other core stays idle.

With --threads=N (N > 1; --cpu then defaults to all cores, "0-{N-1}") each build runs N
threads and has the cores to itself in its turns. Its cost is then the wall time of its turns,
polled every 10 ms so that its last, cut turn counts as far as it ran: a team's waiting thread
may spin or sleep, so CPU time does not measure it.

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
    print(f"{sys.argv[0]}: {message}\nusage: {sys.argv[0]} BIN_A BIN_B RUN [ROUNDS] [DRIVE t0] [--slice=S] [--cpu=LIST] "
          "[--threads=N]",
          file=sys.stderr)
    sys.exit(2)


def number(kind, text, what):
    """text as kind (int or float), or a usage error naming what it was for."""
    try:
        return kind(text)
    except ValueError:
        usage(f"{what} must be a number, not {text!r}")


def parse():
    options = {"slice": 0.2, "cpu": None, "threads": 1}
    positional = []
    for arg in sys.argv[1:]:
        if arg.startswith("--slice="):
            options["slice"] = number(float, arg.split("=", 1)[1], "--slice")
        elif arg.startswith("--cpu="):
            options["cpu"] = arg.split("=", 1)[1]
        elif arg.startswith("--threads="):
            options["threads"] = number(int, arg.split("=", 1)[1], "--threads")
        elif arg.startswith("--"):
            usage(f"unknown option {arg}")
        else:
            positional.append(arg)
    if not 3 <= len(positional) <= 5:
        usage("expected BIN_A BIN_B RUN [ROUNDS] [DRIVE]")
    a, b, run = positional[:3]
    rounds = number(int, positional[3], "ROUNDS") if len(positional) > 3 else 4
    drive = positional[4] if len(positional) > 4 else "4"
    if not number(float, drive, "DRIVE") > 0:
        usage(f"DRIVE must be positive, not {drive}")
    for binary in (a, b):
        if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
            usage(f"not an executable: {binary}")
    for need in ("checkpoints/settled.ckpt", "preset.json", "run.log"):
        if not os.path.isfile(os.path.join(run, need)):
            usage(f"{run} has no {need} (a finished build)")
    if rounds < 2 or rounds % 2 or options["slice"] <= 0 or options["threads"] < 1:
        usage("ROUNDS must be even (each build goes first as often), --threads at least 1, --slice positive")
    if options["cpu"] is None:
        options["cpu"] = "1" if options["threads"] == 1 else f"0-{options['threads'] - 1}"
    return a, b, run, rounds, drive, options


def start(binary, run, folder, drive, cpu, threads):
    """A drive of `binary` from RUN's settled packing in a fresh folder, stopped at once."""
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(os.path.join(folder, "checkpoints"))
    shutil.copy(os.path.join(run, "checkpoints", "settled.ckpt"), os.path.join(folder, "checkpoints"))
    for name in ("run.log", "preset.json"):
        shutil.copy(os.path.join(run, name), folder)
    p = subprocess.Popen(["taskset", "-c", cpu, binary, "--quiet", "-j", str(threads), "simulate",
                          "-p", os.path.join(run, "preset.json"), "-o", folder, "--resume",
                          "--set", f"run.duration={drive}", "--set", "sampling.t_start=0",
                          "--set", f"sampling.t_end={drive}", "--set", "run.checkpoint_every=100000000"])
    os.kill(p.pid, signal.SIGSTOP)
    _, status = os.waitpid(p.pid, os.WUNTRACED)
    if not os.WIFSTOPPED(status):  # it ended before it could be stopped
        p.returncode = os.waitstatus_to_exitcode(status)
        sys.exit(f"{sys.argv[0]}: {binary} exited at once (status {status})")
    return p


def one_round(builds, run, drive, options, scratch):
    """Runs the builds in turns of options['slice'] seconds; returns each one's CPU seconds.
    Whatever ends the round early (a failed build, an interrupt), no build is left stopped."""
    procs = {}
    try:
        for tag, binary in builds:
            procs[tag] = start(binary, run, os.path.join(scratch, tag), drive, options["cpu"], options["threads"])
        return take_turns(procs, [tag for tag, _ in builds], options)
    finally:
        for p in procs.values():
            if p.returncode is None and p.poll() is None:
                p.kill()
                p.wait()


def run_turn(pid, options):
    """Continues pid for one turn; returns (wall seconds it ran, its wait status, its rusage)."""
    began = time.monotonic()
    os.kill(pid, signal.SIGCONT)
    if options["threads"] == 1:
        time.sleep(options["slice"])
    else:  # poll, so that an exit ends the turn's clock
        while time.monotonic() - began < options["slice"]:
            time.sleep(0.01)
            if os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None:
                break
    ran = time.monotonic() - began
    os.kill(pid, signal.SIGSTOP)  # ignored once it has exited
    _, status, usage_of = os.wait4(pid, os.WUNTRACED)  # its stop, or its exit
    return ran, status, usage_of


def take_turns(procs, order, options):
    """Each build's cost: its CPU seconds on one thread, else the wall seconds of its turns."""
    cost = {}
    wall = {tag: 0.0 for tag in order}
    alive = list(order)
    turn = 0
    while alive:
        tag = alive[turn % len(alive)]
        ran, status, usage_of = run_turn(procs[tag].pid, options)
        wall[tag] += ran
        if os.WIFSTOPPED(status):
            turn += 1
            continue
        procs[tag].returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        if procs[tag].returncode != 0:
            sys.exit(f"{sys.argv[0]}: build {tag} failed (status {status})")
        cost[tag] = usage_of.ru_utime + usage_of.ru_stime if options["threads"] == 1 else wall[tag]
        alive.remove(tag)
    return cost


def main():
    a, b, run, rounds, drive, options = parse()
    print(f"A: {a}\nB: {b}")
    print(f"drive: {run}, {drive} t0 from its settled packing, {options['threads']} thread(s) each on cpu "
          f"{options['cpu']}, turns of {options['slice']} s, {rounds} rounds; cost: "
          f"{'CPU' if options['threads'] == 1 else 'wall'} seconds")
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
