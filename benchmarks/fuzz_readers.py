"""A coverage-guided fuzz harness for the readers of ``lts`` (issue 15).

Feeds bytes to :func:`lts.read_aut` (graph and compiled reader) and, when the
bytes are JSON, to :func:`lts.from_gymnasium` as a P table. The contract is
the one the Hypothesis tests in ``tests/lts/test_fuzz.py`` check: a world, an
:class:`~lts.LtsFormatError` naming a line of the input (``.aut``), or a
:class:`~lts.ReversibilityError` (P tables); any other exception is a bug and
ends the run with its input.

With `atheris <https://github.com/google/atheris>`_ installed it runs under
libFuzzer (pass libFuzzer's options, e.g. ``-max_total_time=60``); without it
a seeded mutation loop over a few valid files runs instead, so the harness
works anywhere.

Run::

    python benchmarks/fuzz_readers.py --runs 20000 --seed 1    # the mutation loop
    python benchmarks/fuzz_readers.py -max_total_time=60        # under atheris
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import random
import sys
import time

import lts
from lts.errors import LtsFormatError, ReversibilityError

SEEDS = [
    b'des (0, 3, 2)\n(0, "send(d1, true)", 1)\n(1, i, 0)\n(1, tau, 1)\n',
    b"des (0, 0, 1)\n",
    b'des (1, 2, 3)\r\n(0, a, 1)\r\n(1, "b c", 2)\r\n',
    b'{"0": {"0": [[1.0, 0, 0.0, false]]}}',
    b'[{"0": [[0.5, 0, 1.0, false], [0.5, 1, 0.0, true]]}, {"0": [[1.0, 1, 0.0, true]]}]',
]
ALPHABET = b'(),"\n\r \t0123456789des{}[]:.-aitruefl\x00\xff'


def one_input(data: bytes) -> None:
    """Read ``data`` every way; raise AssertionError (or the stray exception) on a bug."""
    n_lines = data.count(b"\n") + 1
    for compiled in (False, True):
        try:
            lts.read_aut(io.BytesIO(data), compiled=compiled)
        except LtsFormatError as err:
            if not (isinstance(err.line, int) and 1 <= err.line <= n_lines):
                raise AssertionError(f"no line of the input: {err!r}") from err
    try:
        table = json.loads(data)
    except (ValueError, RecursionError):
        return
    with contextlib.suppress(ReversibilityError):
        lts.from_gymnasium(table)


def mutate(data: bytes, rng: random.Random) -> bytes:
    raw = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        i = rng.randint(0, len(raw))
        op = rng.randrange(5)
        if op == 0:
            raw[i:i] = bytes([rng.choice(ALPHABET)])
        elif op == 1:
            del raw[i : i + 1]
        elif op == 2 and i < len(raw):
            raw[i] = rng.randrange(256)
        elif op == 3:
            del raw[i:]
        else:
            raw[i:i] = b"9" * rng.randint(1, 25)
    return bytes(raw)


def mutation_loop(runs: int, seed: int) -> None:
    rng = random.Random(seed)
    start = time.perf_counter()
    for k in range(runs):
        data = mutate(rng.choice(SEEDS), rng)
        try:
            one_input(data)
        except Exception:
            print(f"run {k}: a bug on input {data!r}", file=sys.stderr)
            raise
    elapsed = time.perf_counter() - start
    print(f"{runs} inputs, no bug, {runs / elapsed:,.0f} inputs/s (seed {seed})")


def main() -> None:
    try:
        import atheris  # type: ignore[import-not-found]
    except ImportError:
        parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
        parser.add_argument("--runs", type=int, default=10_000)
        parser.add_argument("--seed", type=int, default=0)
        args = parser.parse_args()
        mutation_loop(args.runs, args.seed)
        return
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
