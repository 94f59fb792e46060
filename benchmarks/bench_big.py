"""A VLTS-scale world, end to end (issue 24; SPEC §12): read, save, load, classify, check.

Generates once, and caches, a synthetic ``.aut`` file of the shape of the
largest case of the VLTS benchmark suite, ``cwi_33949_165318`` (33,949,609
states and 165,318,222 transitions at the default size), then runs each
stage in a fresh process, so that one stage's peak memory does not hide in
another's, and prints its wall and CPU seconds and peak resident memory:

* ``read``: ``lts.read_aut(path, compiled=True)``;
* ``save``: ``lts.save`` of the world read (to the cache);
* ``load``: ``lts.load(folder, mmap=True)``, and its first use (the CSR
  offsets, which read and verify the arrays);
* ``classify``: ``rv.classify`` of every pair, one action undoing another;
* ``strategies``: ``rv.classify(reverses="strategies", hold="strong-cyclic")``;
* ``check``: ``rv.check`` with witnesses.

A stage the library cannot do yet is reported as "not available" with the
reason (``rv.check`` of a compiled world is being built elsewhere), never
faked. Beside them are the published figures for *strong bisimulation* of
the real ``cwi_33949_165318`` by mCRL2's ``ltsconvert`` (281 s, 16.7 GB) and
by ``boa`` (31.5 s, 2.8 GB): another problem, on another machine, for scale
only.

The generator (``generate``, seeded) imitates what the VLTS files in
``../shared/data/aut/`` share (``cwi_1_2``, ``cwi_3_14``, ``vasy_8_24``):
states numbered breadth-first, so transitions go mostly forward to nearby
numbers (90 % forward, median distance about three times the square root of
the state count, none to a far state), every state has at least one
outgoing transition (out-degree 1 + Poisson, mean 165,318,222 / 33,949,609
= 4.87), lines sorted by source as tools write them, and a label mix
dominated by the internal action ``i`` (half the transitions) with 31
visible labels, Zipf-distributed, quoted (``"r1(d3)"``). The label count
of the real file is not in our data; 32 is a guess of that order.

The cache is ``benchmarks/.cache/`` (git-ignored; ``--cache`` moves it): the
``.aut`` file (about 25 bytes per transition: 4 GB at the default size) and
the saved world (12 bytes per transition). Stages run with a ``--timeout``
each (default 20 minutes).

Run::

    python benchmarks/bench_big.py --transitions 20000000          # 2 x 10^7
    python benchmarks/bench_big.py                                  # the full size: ~16 GB
    python benchmarks/bench_big.py --transitions 20000000 --stages read,load
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

#: The published size of cwi_33949_165318.
VLTS_STATES = 33_949_609
VLTS_TRANSITIONS = 165_318_222
#: Published figures for strong bisimulation reduction of cwi_33949_165318.
PUBLISHED = [
    ("mCRL2 ltsconvert (strong bisimulation)", 281.0, 16.7),
    ("boa (strong bisimulation)", 31.5, 2.8),
]
STAGES = ["read", "save", "load", "classify", "strategies", "check"]
CACHE = Path(__file__).resolve().parent / ".cache"
#: The share of transitions labelled ``i`` and the number of visible labels.
INTERNAL_SHARE = 0.5
VISIBLE_LABELS = 31
#: The share of transitions that go back to a lower-numbered state.
BACKWARD_SHARE = 0.1
#: The locality window, in multiples of the square root of the state count.
WINDOW = 6.0
#: Transitions generated and written per block (bounded memory).
BLOCK = 1 << 21


def sizes(transitions: int) -> tuple[int, int]:
    """``(n_states, n_transitions)`` scaled to ``cwi_33949_165318``'s ratio."""
    states = max(2, round(transitions * VLTS_STATES / VLTS_TRANSITIONS))
    return states, transitions


def generate(path: Path, transitions: int, *, seed: int = 0) -> dict[str, Any]:
    """Write the synthetic file (see the module docstring) in blocks; its description."""
    rng = np.random.default_rng(seed)
    n, m = sizes(transitions)
    # Out-degrees 1 + Poisson, adjusted so that they sum to m exactly.
    degree = 1 + rng.poisson(m / n - 1, n)
    excess = int(degree.sum()) - m
    while excess != 0:
        k = min(abs(excess), n)
        picks = rng.choice(n, size=k, replace=False)
        if excess > 0:
            picks = picks[degree[picks] > 1]
            degree[picks] -= 1
            excess -= len(picks)
        else:
            degree[picks] += 1
            excess += len(picks)
    visible = np.arange(1, VISIBLE_LABELS + 1, dtype=np.float64) ** -1.0
    label_p = np.concatenate([[INTERNAL_SHARE], (1 - INTERNAL_SHARE) * visible / visible.sum()])
    names = np.asarray(["i"] + [f'"r{k % 4}(d{k})"' for k in range(VISIBLE_LABELS)])
    window = max(1, int(WINDOW * np.sqrt(n)))
    ends = np.cumsum(degree)
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", encoding="ascii", newline="\n") as f:
        f.write(f"des (0, {m}, {n})\n")
        for lo in range(0, m, BLOCK):
            hi = min(lo + BLOCK, m)
            src = np.searchsorted(ends, np.arange(lo, hi), side="right")  # sorted by source
            k = hi - lo
            offset = rng.integers(1, window + 1, k)
            back = rng.random(k) < BACKWARD_SHARE
            dst = np.where(back, src - offset, src + offset)
            dst = np.where((dst < 0) | (dst >= n), rng.integers(0, n, k), dst)
            label = names[rng.choice(len(names), size=k, p=label_p)]
            rows = zip(src.tolist(), label.tolist(), dst.tolist(), strict=True)
            f.write("".join([f"({s}, {a}, {t})\n" for s, a, t in rows]))
    os.replace(tmp, path)
    return {"states": n, "transitions": m, "seed": seed, "bytes": path.stat().st_size}


# --------------------------------------------------------------------------
# one stage, in its own process


def _status() -> dict[str, int]:
    out = {}
    with open("/proc/self/status") as f:
        for line in f:
            key, _, value = line.partition(":")
            if key in ("VmRSS", "VmHWM"):
                out[key] = int(value.split()[0]) * 1024
    return out


def _reset_peak() -> bool:
    """Reset VmHWM (Linux), so that the peak is this stage's, not its setup's."""
    try:
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")
        return True
    except OSError:
        return False


def run_stage(stage: str, aut: Path, folder: Path) -> dict[str, Any]:
    import lts
    import reversibility as rv

    setup: Any = None
    if stage in ("save",):
        setup = lts.read_aut(aut, compiled=True)
    elif stage in ("classify", "strategies", "check"):
        setup = lts.load(folder, mmap=True)
    start_rss = _status()["VmRSS"]
    reset = _reset_peak()
    w0, c0 = time.perf_counter(), time.process_time()
    result: dict[str, Any] = {}
    try:
        if stage == "read":
            C = lts.read_aut(aut, compiled=True)
            result["note"] = f"{C.n_transitions + C.duplicates:,} lines"
        elif stage == "save":
            lts.save(setup, folder)
        elif stage == "load":
            C = lts.load(folder, mmap=True)
            loaded = time.perf_counter() - w0
            rss = _status()["VmRSS"]
            result["load_wall"], result["load_rss"] = loaded, rss
            C.out_ptr  # noqa: B018 - the first use reads and verifies the arrays
            used = time.perf_counter() - w0 - loaded
            result["note"] = (
                f"load(mmap=True) {loaded:.3f} s, RSS {rss / 2**20:.0f} MB after it (the "
                f"interpreter {start_rss / 2**20:.0f} MB); then {used:.2f} s to first use "
                "(reads and verifies the arrays)"
            )
        elif stage == "classify":
            # classify answers a Verdicts mapping; its bool array is read, never its keys
            # (numpy would turn the mapping into an array of every (state, action) tuple).
            verdict = rv.classify(setup).array
            result["note"] = f"{int(np.count_nonzero(verdict)):,} of {len(verdict):,} reversible"
        elif stage == "strategies":
            verdict = rv.classify(setup, reverses="strategies", hold="strong-cyclic").array
            result["note"] = f"{int(np.count_nonzero(verdict)):,} of {len(verdict):,} reversible"
        elif stage == "check":
            report = rv.check(setup)
            # Counted on the report's array: the list of pairs would build a tuple per pair.
            result["note"] = f"{int(np.count_nonzero(report.codes == 0)):,} irreversible"
    except lts.LtsTypeError as err:
        result["unavailable"] = str(err)
    result["wall"] = time.perf_counter() - w0
    result["cpu"] = time.process_time() - c0
    status = _status()
    result["peak"] = status["VmHWM"]
    result["start_rss"] = start_rss
    result["peak_is_stage_only"] = reset
    return result


def in_child(stage: str, aut: Path, folder: Path, timeout: float) -> dict[str, Any]:
    command = [
        sys.executable,
        __file__,
        "--stage",
        stage,
        "--aut",
        str(aut),
        "--folder",
        str(folder),
    ]
    try:
        done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return {"failed": f"not done within {timeout:.0f} s"}
    lines = done.stdout.strip().splitlines()
    if done.returncode != 0 or not lines:
        tail = (done.stderr.strip().splitlines() or [f"exit {done.returncode}"])[-1]
        return {"failed": tail[:120]}
    result: dict[str, Any] = json.loads(lines[-1])
    return result


def report(stage: str, r: dict[str, Any], transitions: int) -> str:
    if "failed" in r:
        return f"  {stage:11s} failed: {r['failed']}"
    if "unavailable" in r:
        return f"  {stage:11s} not available: {r['unavailable'][:90]}"
    rate = f"{transitions / r['wall'] / 1e6:6.2f} M/s" if stage == "read" else " " * 10
    return (
        f"  {stage:11s} {r['wall']:8.2f} s wall {r['cpu']:8.2f} s CPU {rate} "
        f"peak {r['peak'] / 2**30:6.2f} GB (at start {r['start_rss'] / 2**30:5.2f})  "
        f"{r.get('note', '')}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--transitions", type=int, default=VLTS_TRANSITIONS)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cache", type=Path, default=CACHE)
    parser.add_argument("--stages", default=",".join(STAGES), help="comma-separated, in order")
    parser.add_argument("--timeout", type=float, default=1200.0, help="seconds per stage")
    parser.add_argument("--stage", help=argparse.SUPPRESS)  # run one stage (in the child)
    parser.add_argument("--aut", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--folder", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.stage:
        print(json.dumps(run_stage(args.stage, args.aut, args.folder)))
        return
    stages = [s for s in args.stages.split(",") if s]
    unknown = set(stages) - set(STAGES)
    if unknown:
        parser.error(f"unknown stages {sorted(unknown)}; expected some of {STAGES}")
    args.cache.mkdir(parents=True, exist_ok=True)
    n, m = sizes(args.transitions)
    stem = f"vlts_shape_{m}_seed{args.seed}"
    aut, folder, meta = (
        args.cache / f"{stem}.aut",
        args.cache / f"{stem}.lts",
        args.cache / f"{stem}.json",
    )
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load average (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    if not (aut.exists() and meta.exists()):
        print(f"generating {aut.name}: {n:,} states, {m:,} transitions (once; cached) ...")
        t0 = time.perf_counter()
        description = generate(aut, m, seed=args.seed)
        meta.write_text(json.dumps(description))
        print(f"  {time.perf_counter() - t0:.0f} s, {description['bytes'] / 2**30:.2f} GB")
    description = json.loads(meta.read_text())
    print(
        f"\n{aut.name}: {description['states']:,} states, {description['transitions']:,} "
        f"transitions, {description['bytes'] / 2**30:.2f} GB (shape of cwi_33949_165318)"
    )
    if (
        "save" not in stages
        and not folder.exists()
        and set(stages)
        & {
            "load",
            "classify",
            "strategies",
            "check",
        }
    ):
        stages.insert(0, "save")  # the later stages need the saved world
    for stage in stages:
        r = in_child(stage, aut, folder, args.timeout)
        print(report(stage, r, m), flush=True)
    scale = f"{m / VLTS_TRANSITIONS:.3f} of its size" if m != VLTS_TRANSITIONS else "its size"
    print(
        f"\npublished, for the real cwi_33949_165318 ({scale} here), another problem and machine:"
    )
    for name, seconds, gigabytes in PUBLISHED:
        print(f"  {name:40s} {seconds:7.1f} s   {gigabytes:5.1f} GB")


if __name__ == "__main__":
    main()
