"""The serial driver's command rate against the wire-time limit (issue criterion 4).

The emulator is served on a real pseudo-terminal with ``wire_delay=True``:
it holds each reply back by the time the command and the reply would take on
a real 8N2 line (bytes × 11 / baud), since a pseudo-terminal itself passes
bytes at once whatever the baud rate. The baseline is that wire-time limit:
no driver on such a line can exceed ``baud / (11 × bytes per exchange)``
commands per second. The ratio ours / limit says how much the driver, the
terminal layer and the emulator's thread add on top (1.0 is the wire alone).

The driver is opened with ``confirm=False``, so that a command is one
exchange and the rate compares with the wire limit; with its defaults a
reading of an unknown value takes at least two exchanges (consensus), which
halves these rates on a clean line (``benchmarks/soak_serial.py`` measures
the defaults on faulty lines).

For reference it also prints the rate with no wire delay at all, over the
pseudo-terminal and through the in-process URL handler: the driver's own
overhead per command.

Run::

    python benchmarks/bench_serial.py                  # 9600 and 115200 baud
    python benchmarks/bench_serial.py --seconds 5 --bauds 9600 38400 115200
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Callable

from robot import protocol as kp
from robot.emulator import serve_pty
from robot.khepera import KheperaSerial
from robot.sim import KheperaSim

#: The commands timed: the experiment's reads (counters, sensors, status).
MIX = ("H", "N", "K")


def _reply_bytes(sim: KheperaSim) -> dict[str, int]:
    """Bytes on the line for one exchange of each command of the mix, at rest."""
    replies = {
        "H": kp.format_reply("h", *sim.wheels()),
        "N": kp.format_reply("n", *sim.proximity()),
        "K": kp.format_reply("k", 1, 1, 0, 1, 1, 0),
    }
    return {c: len(kp.encode_command(c)) + len(replies[c]) for c in MIX}


def _rate(call: Callable[[], object], seconds: float) -> tuple[int, float]:
    """Calls made and seconds taken, running ``call`` for about ``seconds``."""
    n = 0
    start = time.perf_counter()
    while True:
        call()
        n += 1
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return n, elapsed


def _commands(kh: KheperaSerial, letter: str) -> Callable[[], object]:
    return {"H": kh.wheels, "N": kh.proximity, "K": kh.status}[letter]


def bench(bauds: list[int], seconds: float) -> None:
    print(f"{'line':<28}{'cmd':>4}{'bytes':>7}{'ours cmd/s':>12}{'limit cmd/s':>13}{'ratio':>7}")
    for baud in bauds:
        sim = KheperaSim("I", seed=0, noise=0.0)
        sizes = _reply_bytes(sim)
        with (
            serve_pty(sim, wire_delay=True, baudrate=baud) as path,
            KheperaSerial(path, baudrate=baud, timing="polls", confirm=False) as kh,
        ):
            for letter in MIX:
                n, t = _rate(_commands(kh, letter), seconds)
                ours = n / t
                limit = baud / (kp.BITS_PER_BYTE * sizes[letter])
                label = f"pty, wire delay, {baud} baud"
                print(
                    f"{label:<28}{letter:>4}{sizes[letter]:>7}{ours:>12.1f}{limit:>13.1f}"
                    f"{ours / limit:>7.2f}"
                )
            assert kh.stats.failures == {}, kh.stats
    for label, opener in (
        ("pty, no wire delay", "pty"),
        ("URL handler (in-process)", "url"),
    ):
        sim = KheperaSim("I", seed=0, noise=0.0)
        if opener == "pty":
            with serve_pty(sim) as path, KheperaSerial(path, timing="polls", confirm=False) as kh:
                n, t = _rate(kh.wheels, seconds)
        else:
            with KheperaSerial("khepera-sim://?noise=0", timing="polls", confirm=False) as kh:
                n, t = _rate(kh.wheels, seconds)
        print(f"{label:<28}{'H':>4}{'':>7}{n / t:>12.1f}{'-':>13}{'-':>7}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--bauds", type=int, nargs="+", default=[9600, 115200])
    parser.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    bench(args.bauds, args.seconds)


if __name__ == "__main__":
    main()
