"""A fault soak of the serial driver with its defaults (issue 15, done-when 4).

The driver (:class:`robot.khepera.KheperaSerial`, default options: the ones
``reversibility run --robot`` uses) talks to the in-process firmware emulator
through its URL ``khepera-sim://``, whose line drops and garbles bytes at a
rate in both directions (commands and replies). A random mix of every
command of the Robot interface and the protocol — counters, speeds, status,
sensors, versions, setting the counters, moves (some into walls: stalls),
and stops of a robot set turning at random speeds — runs until the driver
has been asked for ``--commands`` commands. Every value a call returns is
compared with the emulator's ground truth, and the robot's state after every
stop and every stalled move:

- ``wrong``: values returned that differ from the truth (must be 0);
- ``turning``: ``stop()`` or a stalled ``move()`` returned while the robot
  still held a non-zero set speed or a wheel still turned (must be 0);
- ``hangs``: calls that took longer than ``--hang`` seconds (must be 0;
  ``max s`` is the longest call);
  a call that really hangs ends the run with its stack after ``--hang * 10``;
- ``raised``: calls that raised :class:`~robot.errors.ProtocolError`, the
  allowed outcome when retries do not mend the line.

The baseline, run in the same process: the same mix on a clean line (the
commands per second ratio says what the faults cost) and the same faulty
line with ``confirm=False`` (the old unconfirmed default: its ``wrong``
column is what confirmation removes).

Run::

    python benchmarks/soak_serial.py                  # 10^4 commands per line
    python benchmarks/soak_serial.py --commands 2000 --rates 0.01
"""

from __future__ import annotations

import argparse
import faulthandler
import logging
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robot import protocol as kp
from robot.emulator import Firmware
from robot.errors import ProtocolError
from robot.interface import ACTIONS_2D
from robot.khepera import KheperaSerial

#: The operations of the mix and their weights.
OPS = ("B", "E", "H", "K", "N", "O", "G", "reset", "move", "stop")
WEIGHTS = (1, 1, 3, 2, 3, 1, 2, 0.5, 1, 1)


@dataclass
class Tally:
    """Counts of one soak."""

    line: str
    calls: int = 0
    ok: int = 0
    wrong: int = 0
    turning: int = 0
    hangs: int = 0
    raised: int = 0
    commands: int = 0
    exchanges: int = 0
    seconds: float = 0.0
    longest: float = 0.0
    wrong_ops: dict[str, int] = field(default_factory=dict)

    @property
    def rate(self) -> float:
        return self.commands / self.seconds if self.seconds else 0.0


def _at_rest(fw: Firmware) -> bool:
    """The robot holds no speed and no wheel turns (in the firmware's speed unit)."""
    status = fw.status()
    speeds = fw.backend.speeds()
    if status.left_mode == kp.MODE_SPEED or status.right_mode == kp.MODE_SPEED:
        return fw._set_speeds == (0, 0) and speeds == (0, 0)
    return status.on_target and speeds == (0, 0)


def soak(
    line: str, faults: str, *, commands: int, seed: int, hang_s: float, **driver: Any
) -> Tally:
    """Run the mix through ``khepera-sim://?<faults>`` until ``commands`` commands."""
    url = f"khepera-sim://?arena=II&seed=0&noise=0&fault_seed={seed}&{faults}".rstrip("&")
    rng = np.random.default_rng(seed)
    tally = Tally(line)
    p = np.array(WEIGHTS) / sum(WEIGHTS)
    start = time.perf_counter()
    with KheperaSerial(url, timing="polls", check_version=False, **driver) as kh:
        fw: Firmware = kh.port.firmware
        sim = fw.backend.sim  # type: ignore[attr-defined]
        while kh.stats.commands < commands:
            op = OPS[int(rng.choice(len(OPS), p=p))]
            tally.calls += 1
            t0 = time.perf_counter()
            # A last guard: a call that really hangs ends the run with its stack.
            faulthandler.dump_traceback_later(10 * hang_s, exit=True)
            try:
                good = _run(op, kh, fw, sim, rng, tally)
            except ProtocolError:
                tally.raised += 1
                good = None
            finally:
                faulthandler.cancel_dump_traceback_later()
            took = time.perf_counter() - t0
            tally.longest = max(tally.longest, took)
            if took > hang_s:
                tally.hangs += 1
            if good is True:
                tally.ok += 1
            elif good is False:
                tally.wrong += 1
                tally.wrong_ops[op] = tally.wrong_ops.get(op, 0) + 1
        tally.commands = kh.stats.commands
        tally.exchanges = kh.stats.exchanges
    tally.seconds = time.perf_counter() - start
    return tally


def _run(
    op: str, kh: KheperaSerial, fw: Firmware, sim: Any, rng: np.random.Generator, tally: Tally
) -> bool:
    if op == "B":
        return kh.bios() == ("5.02", "5")
    if op == "E":
        return kh.speeds() == fw.backend.speeds()
    if op == "H":
        return kh.wheels() == sim.wheels()
    if op == "K":
        return kh.status() == fw.status()  # K steps only a moving robot
    if op == "N":
        return kh.proximity() == sim.proximity()
    if op == "O":
        return kh.ambient() == (500,) * 8
    if op == "G":
        values = tuple(int(v) for v in rng.integers(-(10**6), 10**6, size=2))
        kh.set_counters(*values)
        return sim.wheels() == values
    if op == "reset":
        kh.reset_counters()
        return sim.wheels() == (0, 0)
    if op == "move":
        result = kh.move(*ACTIONS_2D[int(rng.integers(len(ACTIONS_2D)))])
        if result.stalled and not _at_rest(fw):
            tally.turning += 1
            return False
        return result.wheels == sim.wheels()
    # "stop": set the robot turning at random speeds, let it run, stop it.
    speeds = tuple(int(v) for v in rng.integers(-20, 21, size=2))
    try:
        if speeds != (0, 0):
            kh.set_speeds(*speeds)
        for _ in range(int(rng.integers(1, 20))):
            kh.status()  # each poll runs the emulated robot for 10 ms
    except ProtocolError:
        pass  # the robot may be turning or not: the stop must cope either way
    kh.stop()
    if not _at_rest(fw):
        tally.turning += 1
        return False
    return True


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--commands", type=int, default=10_000, help="per line (default 10^4)")
    parser.add_argument("--rates", type=float, nargs="+", default=[0.01, 0.05],
                        help="byte fault rates (default 0.01 0.05)")  # fmt: skip
    parser.add_argument("--seed", type=int, default=1, help="fault and mix seed (default 1)")
    parser.add_argument("--hang", type=float, default=10.0,
                        help="seconds before a call is a hang (default 10)")  # fmt: skip
    parser.add_argument("--no-baseline", action="store_true",
                        help="skip the confirm=False runs")  # fmt: skip
    args = parser.parse_args()
    logging.basicConfig(level=logging.CRITICAL)

    lines = [("clean", "")]
    for rate in args.rates:
        pct = f"{rate:.0%}"
        lines += [
            (f"garble {pct}", f"garble={rate}"),
            (f"drop {pct}", f"drop={rate}"),
            (f"garble+drop {pct}", f"garble={rate}&drop={rate}"),
        ]
    head = (
        f"{'line (both directions)':<24}{'driver':>9}{'calls':>7}{'ok':>7}{'raised':>7}"
        f"{'wrong':>6}{'turning':>8}{'hangs':>6}{'max s':>7}{'exch/cmd':>9}{'cmd/s':>8}"
        f"{'ratio':>7}"
    )
    print(head)
    clean_rate = 0.0
    for label, faults in lines:
        runs = [("defaults", {})]
        if faults and not args.no_baseline:
            runs.append(("confirm=0", {"confirm": False}))
        for driver, options in runs:
            tally = soak(
                label, faults, commands=args.commands, seed=args.seed, hang_s=args.hang, **options
            )
            if not faults:
                clean_rate = tally.rate
            ratio = tally.rate / clean_rate if clean_rate else float("nan")
            print(
                f"{label:<24}{driver:>9}{tally.calls:>7}{tally.ok:>7}{tally.raised:>7}"
                f"{tally.wrong:>6}{tally.turning:>8}{tally.hangs:>6}{tally.longest:>7.2f}"
                f"{tally.exchanges / tally.commands:>9.2f}{tally.rate:>8.0f}{ratio:>7.2f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
