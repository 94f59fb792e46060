"""A coverage-guided fuzz harness for the readers of ``lts`` (issue 15).

Feeds bytes to :func:`lts.read_aut` (graph and compiled reader), to both of
the streaming reader's line parsers (the compiled one and its pure-Python
twin, which must agree with each other and with the whole-file reference
parser, in whole and in trickling reads), to :func:`lts.read_drn` (Storm's
DRN) and, when the bytes are JSON, to :func:`lts.from_gymnasium` as a P
table. The contract is the one the Hypothesis tests in
``tests/lts/test_fuzz.py`` and ``tests/lts/test_aut_stream.py`` check: a
world, an :class:`~lts.LtsFormatError` naming a line of the input (``.aut``,
DRN), or a :class:`~lts.ReversibilityError` (P tables); any other exception
is a bug and ends the run with its input.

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
from lts._autgrammar import Parsed, parse_header, parse_reference
from lts._autstream import NATIVE, stream
from lts.errors import LtsFormatError, ReversibilityError

SEEDS = [
    b"@type: MDP\n@parameters\n\n@reward_models\n\n@nr_states\n2\n@nr_choices\n2\n@model\n"
    b"state 0 init\n\taction a\n\t\t0 : 0.5\n\t\t1 : 1/2\nstate 1\n\taction b\n\t\t0 : 1\n",
    b'des (0, 3, 2)\n(0, "send(d1, true)", 1)\n(1, i, 0)\n(1, tau, 1)\n',
    b"des (0, 0, 1)\n",
    b'des (1, 2, 3)\r\n(0, a, 1)\r\n(1, "b c", 2)\r\n',
    b'{"0": {"0": [[1.0, 0, 0.0, false]]}}',
    b'[{"0": [[0.5, 0, 1.0, false], [0.5, 1, 0.0, true]]}, {"0": [[1.0, 1, 0.0, true]]}]',
]
ALPHABET = b'(),"\n\r \t0123456789des{}[]:.-/@aitruefl\x00\xff'


class _Trickle:
    """Reads of at most 3 bytes, as a pipe may give them."""

    def __init__(self, data: bytes) -> None:
        self.data = data

    def read(self, size: int = -1) -> bytes:
        n = len(self.data) if size < 0 else min(size, 3)
        piece, self.data = self.data[:n], self.data[n:]
        return piece


def _parse(read: object) -> tuple[object, ...]:
    try:
        _, parsed, _ = stream(read, native=_NATIVE_NOW[0])
    except LtsFormatError as err:
        return ("error", err.line, str(err))
    return ("ok", parsed.src.tolist(), parsed.act.tolist(), parsed.dst.tolist(), parsed.labels)


_NATIVE_NOW = [False]


def _twins_agree(data: bytes) -> None:
    try:
        reference: tuple[object, ...] = (
            "ok",
            *_fields(parse_reference(data, parse_header(data))),
        )
    except LtsFormatError as err:
        reference = ("error", err.line, str(err))
    for native in (False, True) if NATIVE else (False,):
        _NATIVE_NOW[0] = native
        for source in (io.BytesIO(data), _Trickle(data)):
            got = _parse(source)
            if got != reference:
                raise AssertionError(f"the parsers disagree ({native=}): {got} != {reference}")


def _fields(parsed: Parsed) -> tuple[object, ...]:
    return parsed.src.tolist(), parsed.act.tolist(), parsed.dst.tolist(), parsed.labels


def one_input(data: bytes) -> None:
    """Read ``data`` every way; raise AssertionError (or the stray exception) on a bug."""
    n_lines = data.count(b"\n") + 1
    for compiled in (False, True):
        try:
            lts.read_aut(io.BytesIO(data), compiled=compiled)
        except LtsFormatError as err:
            if not (isinstance(err.line, int) and 1 <= err.line <= n_lines):
                raise AssertionError(f"no line of the input: {err!r}") from err
    _twins_agree(data)
    try:
        lts.read_drn(io.BytesIO(data))
    except LtsFormatError as err:
        if not (err.line is None or 1 <= err.line <= n_lines):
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
