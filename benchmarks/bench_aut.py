"""Reading ``.aut`` files (SPEC §8 and §12: the compiled form at ≥ 5 M transitions/s, streaming).

Reads two files, each several times, and prints transitions per second for

* ``read_aut(path, compiled=True)`` -- the fast path, no networkx graph;
* ``read_aut(path)`` -- the same into a :class:`networkx.MultiDiGraph`;
* the baseline, run in the same process: a regular expression per line
  into a ``MultiDiGraph`` (the straightforward reader);

and the ratios to the baseline, with each reader's peak memory (the growth
of the peak resident set of a fresh process that runs it once). The files are
the largest one in
``../shared/data/aut/`` and a generated one of 10^6 transitions, written as
the VLTS files are (sorted by source, ``(s, "label", t)``, some bare labels).
Times are the best of ``--repeat`` runs in wall-clock seconds, with the
process's CPU seconds beside them: on a loaded machine wall-clock time
includes waiting for a core. The load average is printed first.

``--compiled-only`` times only ``read_aut(path, compiled=True)`` on the
generated file, each run in a fresh process, with its peak memory beside the
bound of issue 24 (criterion 1: peak RSS ≤ 1.5 × the final arrays + 200 MB;
the arrays are ``src``, ``act``, ``dst``, ``out_ptr``).

``--junk MB`` reads a valid header followed by ``MB`` megabytes of junk (issue
24: refused in ≤ 2 s with ≤ 100 MB extra memory; issue 27 item 6): a sparse
file of NUL bytes, a file of random bytes, and a FIFO that a writer process
feeds random junk for ever -- each with both readers, in a fresh process.

``--declared N`` reads instead a 22-byte file that *declares* ``N`` states
and no transitions (``des (0, 0, N)``; issue 15 asks for 2³¹−1 to be an error
or a cheap read, under 1 s and 200 MB), with both readers, each in a fresh
process, beside the baseline reader on the same file with ``N`` capped at
``--declared-baseline`` (the baseline builds every declared state, so at
2³¹−1 it exhausts memory).

Run::

    python benchmarks/bench_aut.py                       # 10^6 generated transitions
    python benchmarks/bench_aut.py --compiled-only --transitions 10000000 --repeat 2
    python benchmarks/bench_aut.py --compiled-only --transitions 20000000 --repeat 3
    python benchmarks/bench_aut.py --junk 800
    python benchmarks/bench_aut.py --declared 2147483647
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

import lts

SHARED_AUT = Path(__file__).resolve().parent.parent.parent / "shared" / "data" / "aut"

# The baseline's grammar: quoted labels up to the last quote, bare ones up to a comma.
BASELINE_LINE = re.compile(r'\(\s*(\d+)\s*,\s*(?:"(.*)"|([^,"]*?))\s*,\s*(\d+)\s*\)')


def baseline(path: Path) -> nx.MultiDiGraph:
    """The straightforward reader: a regular expression per line into a MultiDiGraph."""
    G = nx.MultiDiGraph()
    with open(path, encoding="utf-8") as f:
        header = re.fullmatch(r"des\s*\((\d+)\s*,\s*(\d+)\s*,\s*(\d+)\)", f.readline().strip())
        if header is None:
            raise ValueError("bad header")
        G.add_nodes_from(range(int(header[3])))
        for number, line in enumerate(f, start=2):
            match = BASELINE_LINE.fullmatch(line.strip())
            if match is None:
                raise ValueError(f"line {number}: bad transition")
            s, t = int(match[1]), int(match[4])
            label = match[2] if match[2] is not None else match[3]
            if not G.has_edge(s, t, key=label):
                G.add_edge(s, t, key=label)
    G.graph["initial"] = int(header[1])
    return G


def generate(path: Path, n_transitions: int, *, seed: int = 0) -> None:
    """A file as tools write them: sorted by source, mostly quoted labels, some bare."""
    rng = np.random.default_rng(seed)
    n_states = max(n_transitions // 5, 2)
    src = np.sort(rng.integers(0, n_states, n_transitions))
    dst = rng.integers(0, n_states, n_transitions)
    names = ["i", "MIRQ2", '"G !TRUE"', '"r1(d1, true)"', '"s1(dk)"', '"COIN !QUARTER"']
    names += [f'"a{k} !{k % 3}"' for k in range(26)]
    label = np.asarray(names)[rng.integers(0, len(names), n_transitions)]
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(f"des (0, {n_transitions}, {n_states})\n")
        step = 1 << 16
        for k in range(0, n_transitions, step):
            rows = zip(
                src[k : k + step].tolist(),
                label[k : k + step].tolist(),
                dst[k : k + step].tolist(),
                strict=True,
            )
            f.write("".join(f"({s}, {a}, {t})\n" for s, a, t in rows))


def best(run: Callable[[], Any], repeat: int) -> tuple[float, float, Any]:
    """The best wall-clock and CPU seconds over ``repeat`` runs, and the last result."""
    wall, cpu, result = float("inf"), float("inf"), None
    for _ in range(repeat):
        result = None  # free the previous result before timing the next
        w0, c0 = time.perf_counter(), time.process_time()
        result = run()
        wall = min(wall, time.perf_counter() - w0)
        cpu = min(cpu, time.process_time() - c0)
    return wall, cpu, result


# Run in a fresh interpreter: what one read costs in time and in peak memory.
_CHILD = """
import json, resource, sys, time
sys.path.insert(0, {bench_dir!r})
import lts
from bench_aut import baseline


def peak_kb():
    # VmHWM starts afresh at exec; ru_maxrss may carry the parent's peak over.
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


reader = {reader!r}
path = {path!r}
before = peak_kb()
start, cpu = time.perf_counter(), time.process_time()
arrays = 0
try:
    if reader == "baseline":
        result = baseline(path)
    else:
        result = lts.read_aut(path, compiled=reader == "compiled")
    outcome = type(result).__name__
    if reader == "compiled":
        arrays = sum(getattr(result, a).nbytes for a in ("src", "act", "dst", "out_ptr"))
except Exception as err:
    outcome = type(err).__name__ + ": " + str(err)[:70]
wall, cpu = time.perf_counter() - start, time.process_time() - cpu
peak = peak_kb()
print(json.dumps({{"wall": wall, "cpu": cpu, "peak_mb": (peak - before) / 1024,
                  "outcome": outcome, "arrays_mb": arrays / 2**20}}))
"""


def in_child(reader: str, path: Path, *, memory_limit_mb: int = 4096) -> dict[str, Any]:
    """Time and peak memory of one read in a fresh process (address space capped)."""
    code = _CHILD.format(bench_dir=str(Path(__file__).parent), reader=reader, path=str(path))
    limit = f"ulimit -v {memory_limit_mb * 1024}; "
    done = subprocess.run(
        ["sh", "-c", limit + f'exec "{sys.executable}" -c "$0"', code],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0 or not done.stdout.strip():
        tail = (done.stderr.strip().splitlines() or ["killed"])[-1]
        nan = float("nan")
        return {"wall": nan, "cpu": nan, "peak_mb": nan, "outcome": tail[:70], "arrays_mb": 0}
    result: dict[str, Any] = json.loads(done.stdout.strip().splitlines()[-1])
    return result


def bench_declared(n_states: int, baseline_states: int) -> None:
    """The 22-byte file declaring ``n_states`` states, read by each reader in a fresh process."""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "declared.aut"
        path.write_text(f"des (0, 0, {n_states})\n")
        small = Path(tmp) / "declared_small.aut"
        small.write_text(f"des (0, 0, {min(n_states, baseline_states)})\n")
        print(f"\n{path.read_text().strip()!r} ({path.stat().st_size} bytes)")
        rows = [
            (f"read_aut(compiled=True), {n_states} states", in_child("compiled", path)),
            (f"read_aut() -> MultiDiGraph, {n_states} states", in_child("graph", path)),
            (
                f"baseline: regex -> MultiDiGraph, {min(n_states, baseline_states)} states",
                in_child("baseline", small),
            ),
        ]
        print(f"  {'reader':52s} {'wall s':>8s} {'peak MB':>8s}  outcome")
        for name, r in rows:
            print(f"  {name:52s} {r['wall']:8.3f} {r['peak_mb']:8.0f}  {r['outcome']}")
        base = rows[2][1]
        for name, r in rows[:2]:
            if not r["outcome"].startswith("LtsFormatError") and r["outcome"] not in (
                "CompiledLTS",
                "MultiDiGraph",
            ):
                continue  # no ratio for a reader that ran out of memory
            print(
                f"  {name.split(',')[0]}: {base['wall'] / r['wall']:.0f}x less time, "
                f"{base['peak_mb'] / max(r['peak_mb'], 1.0):.0f}x less memory than the baseline "
                f"on {min(n_states, baseline_states)} states"
            )


def bench_compiled(path: Path, repeat: int) -> None:
    """``read_aut(compiled=True)`` of one file, each run in a fresh process (issue 24, 1)."""
    print(f"\n{path.name}: {path.stat().st_size / 2**20:.0f} MB")
    lines = None
    for k in range(repeat):
        r = in_child("compiled", path, memory_limit_mb=8192)
        if lines is None:
            with open(path, "rb") as f:
                lines = int(f.readline().split(b",")[1])
        bound = 1.5 * r["arrays_mb"] + 200
        print(
            f"  run {k + 1}: {r['wall']:6.2f} s wall, {r['cpu']:6.2f} s CPU, "
            f"{lines / r['wall'] / 1e6:5.2f} M transitions/s (wall), "
            f"{lines / r['cpu'] / 1e6:5.2f} (CPU); peak {r['peak_mb']:5.0f} MB beyond the "
            f"interpreter, bound 1.5 x {r['arrays_mb']:.0f} MB arrays + 200 = {bound:.0f} MB  "
            f"[{r['outcome']}]",
            flush=True,
        )


_JUNK_WRITER = """
import os, sys
out = open(sys.argv[1], "wb")
out.write(b"des (0, 1000, 100)\\n")
chunk = bytes(os.urandom(1 << 20))
try:
    for _ in range(int(sys.argv[2])):
        out.write(chunk)
except (BrokenPipeError, OSError):
    pass
"""


def bench_junk(megabytes: int) -> None:
    """A valid header, then ``megabytes`` MB of junk: how long and how much until refused."""
    print(f"\na valid header and {megabytes} MB of junk (issue 24: refused in <= 2 s, <= 100 MB)")
    with tempfile.TemporaryDirectory() as tmp:
        zeros = Path(tmp) / "zeros.aut"
        with open(zeros, "wb") as f:
            f.write(b"des (0, 1000, 100)\n")
            f.truncate(megabytes << 20)  # sparse: NUL bytes that cost no disk
        noise = Path(tmp) / "noise.aut"
        with open(noise, "wb") as f:
            f.write(b"des (0, 1000, 100)\n")
            for _ in range(megabytes):
                f.write(os.urandom(1 << 20))
        fifo = Path(tmp) / "fifo.aut"
        os.mkfifo(fifo)
        print(f"  {'input':44s} {'reader':9s} {'wall s':>7s} {'extra MB':>9s}  outcome")
        for name, path in (
            (f"{megabytes} MB of NUL bytes (one endless line)", zeros),
            (f"{megabytes} MB of random bytes", noise),
            (f"a FIFO fed up to {megabytes} MB of random bytes", fifo),
        ):
            for reader in ("compiled", "graph"):
                writer = None
                if path == fifo:
                    writer = subprocess.Popen(
                        [sys.executable, "-c", _JUNK_WRITER, str(fifo), str(megabytes)]
                    )
                r = in_child(reader, path)
                if writer is not None:
                    writer.wait(timeout=60)
                print(
                    f"  {name:44s} {reader:9s} {r['wall']:7.3f} {r['peak_mb']:9.1f}  "
                    f"{r['outcome'][:60]}"
                )


def bench(path: Path, repeat: int, baseline_repeat: int) -> None:
    m = lts.read_aut(path, compiled=True)
    n = m.n_transitions + m.duplicates  # transition lines, as the header counts them
    print(f"\n{path.name}: {n} transition lines, {m.n_states} states, {m.n_actions} labels")
    wall_b, cpu_b, G_b = best(lambda: baseline(path), baseline_repeat)
    wall_c, cpu_c, C = best(lambda: lts.read_aut(path, compiled=True), repeat)
    wall_g, cpu_g, G = best(lambda: lts.read_aut(path), max(1, min(repeat, baseline_repeat)))
    if G.number_of_edges() != G_b.number_of_edges() or C.n_transitions != G_b.number_of_edges():
        raise SystemExit("the readers disagree on the number of transitions")
    rows = [
        ("read_aut(compiled=True)", wall_c, cpu_c),
        ("read_aut() -> MultiDiGraph", wall_g, cpu_g),
        ("baseline: regex per line -> MultiDiGraph", wall_b, cpu_b),
    ]
    head = ("wall s", "cpu s", "trans/s (wall)", "trans/s (cpu)", "vs baseline")
    print(
        f"  {'reader':42s} {head[0]:>7s} {head[1]:>7s} {head[2]:>15s} {head[3]:>14s} {head[4]:>12s}"
    )
    for name, wall, cpu in rows:
        print(
            f"  {name:42s} {wall:7.3f} {cpu:7.3f} {n / wall:15,.0f} {n / cpu:14,.0f} "
            f"{wall_b / wall:11.1f}x"
        )
    peaks = {reader: in_child(reader, path)["peak_mb"] for reader in ("compiled", "graph")}
    peaks["baseline"] = in_child("baseline", path)["peak_mb"]
    print(
        "  peak memory, one read in a fresh process: "
        + ", ".join(f"{reader} {mb:.0f} MB" for reader, mb in peaks.items())
        + f" (file {path.stat().st_size / 2**20:.0f} MB)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--transitions", type=int, default=10**6)
    parser.add_argument("--repeat", type=int, default=5, help="runs of read_aut per file")
    parser.add_argument("--baseline-repeat", type=int, default=1, help="runs of the baseline")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--declared",
        type=int,
        metavar="N",
        help="read only a file declaring N states and no transitions, e.g. 2147483647",
    )
    parser.add_argument(
        "--declared-baseline",
        type=int,
        default=10**6,
        metavar="N",
        help="the baseline's declared states for --declared (it builds each one)",
    )
    parser.add_argument(
        "--junk", type=int, metavar="MB", help="read a valid header and MB megabytes of junk"
    )
    parser.add_argument(
        "--compiled-only",
        action="store_true",
        help="time only read_aut(compiled=True) on the generated file (for 10^7 transitions, "
        "where the graph readers take minutes)",
    )
    args = parser.parse_args()
    load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
    print(f"load average (1, 5, 15 min): {load} on {os.cpu_count()} cores")
    files = sorted(SHARED_AUT.glob("*.aut"), key=lambda p: p.stat().st_size)
    if args.declared is not None:
        bench_declared(args.declared, args.declared_baseline)
        return
    if args.junk is not None:
        bench_junk(args.junk)
        return
    if args.compiled_only:
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / f"generated_{args.transitions}.aut"
            generate(path, args.transitions, seed=args.seed)
            bench_compiled(path, args.repeat)
        return
    if files:
        bench(files[-1], args.repeat, max(args.baseline_repeat, 3))
    else:
        print(f"(no shared files in {SHARED_AUT})")
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"generated_{args.transitions}.aut"
        generate(path, args.transitions, seed=args.seed)
        bench(path, args.repeat, args.baseline_repeat)


if __name__ == "__main__":
    main()
