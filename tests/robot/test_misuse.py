"""Every public function of ``robot`` refuses bad values.

The design is :mod:`tests.lts.test_misuse`'s (the command line's sweep is
:mod:`tests.reversibility_cli.test_misuse`). The sweep enumerates
``__all__`` of ``robot`` and of each of its
submodules (and the public methods of the classes they export), so a new
public function without a case here fails
:func:`test_every_public_callable_has_a_case`. Each case calls a function
with one bad value and names the kind of error expected:

* ``TYPE``: a :class:`~lts.errors.ReversibilityError` that is also a :class:`TypeError`;
* ``VALUE``: a :class:`~lts.errors.ReversibilityError` that is also a :class:`ValueError`;
* ``PROTOCOL``: a :class:`~robot.errors.ProtocolError` (bytes that break the serial protocol).
"""

from __future__ import annotations

import importlib
import math
import pkgutil
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import robot
from robot import (
    arenas,
    constants,
    engine,
    evaluation,
    experiment,
    faults,
    gym,
    infrared,
    logs,
    pictures,
    plots,
    protocol,
    qlearning,
    reproduce,
    routine,
    wheels,
)
from robot.emulator import (
    Faults,
    Firmware,
    PtyServer,
    SimBackend,
    firmware_from_url,
    is_emulator_url,
    open_url,
    serve_pty,
)
from robot.emulator.url import Serial
from robot.errors import ProtocolError, SimulationError
from robot.khepera import KheperaSerial, open_robot
from robot.sim import KheperaSim
from robot.sweep import (
    SweepConfig,
    expand,
    load_config,
    mean_ci,
    plot_sensitivity,
    read_results,
    run_key,
    run_sweep,
    summarize,
)
from tests.misuse import (
    assert_every_callable_has_a_case,
    assert_exempt_take_no_parameters,
    assert_misuse,
    case_params,
    public_callables,
)

TYPE, VALUE, PROTOCOL = "type", "value", "protocol"
NAN = math.nan


def _modules() -> list[types.ModuleType]:
    """``robot`` and every public submodule (not ``__main__``)."""
    found = [robot]
    for info in pkgutil.walk_packages(robot.__path__, "robot."):
        last = info.name.rsplit(".", 1)[-1]
        if last.startswith("_") or "-" in last:
            continue
        found.append(importlib.import_module(info.name))
    return found


MODULES = _modules()

SIM = KheperaSim("I", seed=0, record=False)
BACKEND = SimBackend(KheperaSim("I", seed=0, record=False))
FIRMWARE = Firmware(SimBackend(KheperaSim("I", seed=0, record=False)))
SERIAL = open_robot("khepera-sim://?arena=I&seed=0")
assert isinstance(SERIAL, KheperaSerial)
PORT = open_url("khepera-sim://?arena=I", timeout=0.1)
WHEELS = wheels.WheelController(speed_limit=2000.0, accel=2500.0, dt=0.01)
SFAULTS = faults.SimFaults()
LEARNER = qlearning.QLearner(delta=600.0)
ENV = gym.KheperaEnv("I")
ENV.reset(seed=0)
PLAN = reproduce.Plan(name="tiny", seeds=1, steps={"1d": 10})
RUN = PLAN.runs()[0]
OUTCOME = reproduce.RunOutcome(run=RUN, curves={}, stalls_per_100=0.0)
SCORES = experiment.Scores((0.5, None, None, 0.5), (0.5, None, None, 0.5))
METRICS = experiment.RunMetrics(1, 0, 0.0, 0, SCORES, SCORES, SCORES, SCORES)
CONFIG = SweepConfig.from_mapping({"sweep": {"seeds": 1, "metrics": ["m"]}})
ROW = logs.LogRow(0, "learn", (100, 100), (0,) * 10, (0,) * 10, False)
SPEC = protocol.COMMANDS["D"]
SENSORS = infrared.InfraredSensors([((0.0, 0.0), (100.0, 0.0))])
ROT, CENTRE = np.eye(2), np.zeros(2)


def _log_writer() -> logs.LogWriter:
    return logs.LogWriter("log.csv")  # the case runs in its own tmp_path


# Public callables that take no value that could be bad, with the reason.
NO_BAD_VALUES = {
    "robot.interface.Robot": "the abstract interface; KheperaSim and KheperaSerial are swept",
    "robot.interface.Robot.move": "abstract; KheperaSim.move and KheperaSerial.move are swept",
    "robot.interface.Robot.reset_counters": "takes no parameters",
    "robot.interface.Robot.wheels": "takes no parameters",
    "robot.interface.Robot.proximity": "takes no parameters",
    "robot.interface.Robot.state": "takes no parameters",
    "robot.interface.Robot.close": "takes no parameters",
    "robot.interface.MoveResult": "a result record the robots build",
    "robot.emulator.firmware.FirmwareStats": "a counter record the firmware builds",
    "robot.emulator.firmware.Reply": "a record the firmware builds",
    "robot.emulator.firmware.FirmwareBackend": "a typing Protocol; SimBackend is swept",
    "robot.emulator.firmware.FirmwareBackend.set_targets": "a Protocol's; SimBackend's is swept",
    "robot.emulator.firmware.FirmwareBackend.set_speeds": "a Protocol's; SimBackend's is swept",
    "robot.emulator.firmware.FirmwareBackend.step": "a Protocol's; SimBackend's is swept",
    "robot.emulator.firmware.FirmwareBackend.on_target": "takes no parameters",
    "robot.emulator.firmware.FirmwareBackend.speeds": "takes no parameters",
    "robot.emulator.firmware.FirmwareBackend.set_counters": "a Protocol's; SimBackend's is swept",
    "robot.emulator.firmware.FirmwareBackend.wheels": "takes no parameters",
    "robot.emulator.firmware.FirmwareBackend.proximity": "takes no parameters",
    "robot.emulator.firmware.Firmware.close": "takes no parameters",
    "robot.emulator.firmware.Firmware.status": "takes no parameters",
    "robot.emulator.firmware.SimBackend.on_target": "takes no parameters",
    "robot.emulator.firmware.SimBackend.speeds": "takes no parameters",
    "robot.emulator.firmware.SimBackend.wheels": "takes no parameters",
    "robot.emulator.firmware.SimBackend.proximity": "takes no parameters",
    "robot.emulator.firmware.SimBackend.close": "takes no parameters",
    "robot.emulator.terminal.PtyServer.start": "takes no parameters",
    "robot.emulator.terminal.PtyServer.close": "takes no parameters",
    "robot.emulator.terminal.PtyServer.pause_reading": "takes no parameters",
    "robot.emulator.terminal.PtyServer.resume_reading": "takes no parameters",
    "robot.emulator.terminal.PtyServer.hang_up": "takes no parameters",
    "robot.emulator.url.registered": "takes no parameters",
    "robot.emulator.url.Serial.open": "takes no parameters",
    "robot.emulator.url.Serial.close": "takes no parameters",
    "robot.emulator.url.Serial.reset_input_buffer": "takes no parameters",
    "robot.emulator.url.Serial.reset_output_buffer": "takes no parameters",
    "robot.engine.Progress.close": "takes no parameters",
    "robot.evaluation.WindowScore": "a result record that windowed_scores builds",
    "robot.routine.LearningRun": "a result record that motion_routine builds",
    "robot.routine.WalkResult": "a result record that censored_walk builds",
    "robot.experiment.ExperimentResult": "a result record that run_experiment builds",
    "robot.experiment.WalkMetrics": "a result record that scalar_metrics builds",
    "robot.experiment.RunMetrics": "a result record that scalar_metrics builds",
    "robot.experiment.Scores": "a result record that scalar_metrics builds",
    "robot.experiment.RunMetrics.as_dict": "takes no parameters",
    "robot.faults.SimFaults.active_stuck": "a hook of the simulator, called with its command count",
    "robot.faults.SimFaults.noise_sd": "a hook of the simulator, called with its command count",
    "robot.faults.SimFaults.draw_stuck": "a hook of the simulator, called with its own generator",
    "robot.gym.KheperaEnv.sense": "takes no parameters",
    "robot.gym.KheperaEnv.render": "takes no parameters",
    "robot.gym.KheperaEnv.close": "takes no parameters",
    "robot.infrared.InfraredSensors.rays": "the simulator's array kernel, fed its own arrays",
    "robot.infrared.InfraredSensors.distances": "the simulator's array kernel, fed its own arrays",
    "robot.infrared.InfraredSensors.readings": "the simulator's array kernel, fed its own arrays",
    "robot.infrared.ray_hits": "the simulator's array kernel, fed its own arrays",
    "robot.protocol.CommandSpec": "a row of the protocol's table COMMANDS",
    "robot.protocol.MotionStatus": "a record that parse_reply's fields fill",
    "robot.khepera.driver.LinkStats": "a counter record the driver builds",
    "robot.khepera.driver.KheperaSerial.bios": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.stop": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.speeds": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.wheels": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.status": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.proximity": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.ambient": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.reset_counters": "takes no parameters",
    "robot.khepera.driver.KheperaSerial.close": "takes no parameters",
    "robot.logs.LogRow": "a record that the experiment builds and read_log parses",
    "robot.logs.LogRow.fields": "takes no parameters",
    "robot.logs.LogWriter.close": "takes no parameters",
    "robot.reproduce.Plan.runs": "takes no parameters",
    "robot.reproduce.PlanRun.describe": "takes no parameters",
    "robot.reproduce.RunOutcome": "a result record that run_one builds",
    "robot.reproduce.RunOutcome.to_json": "takes no parameters",
    "robot.sim.KheperaSim.stop": "takes no parameters",
    "robot.sim.KheperaSim.targets": "takes no parameters",
    "robot.sim.KheperaSim.speeds": "takes no parameters",
    "robot.sim.KheperaSim.on_target": "takes no parameters",
    "robot.sim.KheperaSim.reset_counters": "takes no parameters",
    "robot.sim.KheperaSim.wheels": "takes no parameters",
    "robot.sim.KheperaSim.close": "takes no parameters",
    "robot.sim.KheperaSim.pose": "takes no parameters",
    "robot.sim.KheperaSim.objects": "takes no parameters",
    "robot.sim.KheperaSim.object_outlines": "takes no parameters",
    "robot.sim.KheperaSim.sensor_rays": "takes no parameters",
    "robot.sweep.summary.SummaryRow": "a result record that summarize builds",
    "robot.sweep.run.SweepResult": "a result record that run_sweep builds",
    "robot.sweep.runs.SweepRun": "a record that expand builds",
    "robot.wheels.WheelController.wheels": "takes no parameters",
    "robot.arenas.Movable.world_vertices": "takes no parameters",
    "robot.arenas.Arena.bounds": "takes no parameters",
    "robot.arenas.Arena.segments": "takes no parameters",
}

# Public callables known to accept bad values, each with the strict xfail test
# that fails once they are fixed (and then moves into CASES).
KNOWN_GAPS: dict[str, str] = {}

# name -> list of (description, call, kind)
CASES: dict[str, list[tuple[str, Callable[[], Any], str]]] = {
    # robot.arenas
    "robot.arenas.Arena": [
        ("boundary None", lambda: arenas.Arena("x", None, (0, 0, 0)), TYPE),
        ("two points", lambda: arenas.Arena("x", ((0, 0), (1, 0)), (0, 0, 0)), VALUE),
    ],
    "robot.arenas.Arena.contains": [
        ("None", lambda: arenas.get_arena("I").contains(None), TYPE),
        ("NaN", lambda: arenas.get_arena("I").contains((NAN, 0)), VALUE),
        ("margin a string", lambda: arenas.get_arena("I").contains((1, 1), margin="x"), TYPE),
    ],
    "robot.arenas.Arena.clearance": [
        ("a string", lambda: arenas.get_arena("I").clearance("ab"), TYPE),
        ("NaN", lambda: arenas.get_arena("I").clearance((NAN, 0)), VALUE),
    ],
    "robot.arenas.Movable": [
        ("vertices None", lambda: arenas.Movable(None, (0, 0)), TYPE),
        ("mass negative", lambda: arenas.Movable.box(40, position=(0, 0), mass=-1), VALUE),
    ],
    "robot.arenas.Movable.box": [
        ("negative width", lambda: arenas.Movable.box(-1, position=(0, 0)), VALUE),
        ("width a string", lambda: arenas.Movable.box("x", position=(0, 0)), TYPE),
        ("NaN position", lambda: arenas.Movable.box(40, position=(NAN, 0)), VALUE),
    ],
    "robot.arenas.box_arena": [
        ("negative width", lambda: arenas.box_arena(-5), VALUE),
        ("width a string", lambda: arenas.box_arena("x"), TYPE),
    ],
    "robot.arenas.get_arena": [
        ("unknown", lambda: arenas.get_arena("III"), VALUE),
        ("None", lambda: arenas.get_arena(None), TYPE),
        ("unhashable", lambda: arenas.get_arena([]), TYPE),
    ],
    "robot.arenas.rectangle": [
        ("negative", lambda: arenas.rectangle(-1, 10), VALUE),
        ("NaN", lambda: arenas.rectangle(NAN, 10), VALUE),
        ("a string", lambda: arenas.rectangle("x", 10), TYPE),
    ],
    "robot.arenas.triangle": [
        ("zero", lambda: arenas.triangle(0), VALUE),
        ("None", lambda: arenas.triangle(None), TYPE),
    ],
    # robot.experiment: one run's configuration, run and metrics
    "robot.experiment.run_config": [
        ("None", lambda: experiment.run_config(None, seed=0), TYPE),
        ("unknown key", lambda: experiment.run_config({"bogus": 1}, seed=0), VALUE),
        ("negative seed", lambda: experiment.run_config({}, seed=-1), VALUE),
        ("float seed", lambda: experiment.run_config({}, seed=0.5), TYPE),
    ],
    "robot.experiment.run_experiment": [
        ("None", lambda: experiment.run_experiment(None, seed=0), TYPE),
        ("unknown arena", lambda: experiment.run_experiment({"arena": "XIV"}, seed=0), VALUE),
        ("negative steps", lambda: experiment.run_experiment({"steps": -1}, seed=0), VALUE),
    ],
    "robot.experiment.scalar_metrics": [
        ("None", lambda: experiment.scalar_metrics(None), TYPE),
    ],
    "robot.experiment.RunConfig": [
        ("unknown action set", lambda: experiment.RunConfig(actions="3d"), VALUE),
        ("arena a number", lambda: experiment.RunConfig(arena=1), TYPE),
        ("negative delta", lambda: experiment.RunConfig(delta=-1), VALUE),
        ("sim a list", lambda: experiment.RunConfig(sim=[1]), TYPE),
        ("stuck an int", lambda: experiment.RunConfig(stuck=5), TYPE),
        ("log a number", lambda: experiment.RunConfig(log=5), TYPE),
    ],
    "robot.experiment.RunConfig.from_mapping": [
        ("None", lambda: experiment.RunConfig.from_mapping(None), TYPE),
        ("unknown key", lambda: experiment.RunConfig.from_mapping({"speed": 3}), VALUE),
        ("an option of arena", lambda: experiment.RunConfig.from_mapping({"arena.x": 1}), VALUE),
    ],
    "robot.experiment.RunConfig.with_overrides": [
        ("a list", lambda: experiment.RunConfig().with_overrides([("eps", 1)]), TYPE),
        ("bad value", lambda: experiment.RunConfig().with_overrides({"steps": 0}), VALUE),
    ],
    "robot.experiment.RunMetrics.scores": [
        ("unknown learner", lambda: METRICS.scores("bogus"), VALUE),
        ("unknown scope", lambda: METRICS.scores("q", "some"), VALUE),
    ],
    "robot.experiment.Scores.at": [
        ("not a report point", lambda: SCORES.at(500), VALUE),
        ("a bool", lambda: SCORES.at(True), VALUE),
    ],
    # robot.emulator
    "robot.emulator.firmware.Faults": [
        ("drop 2", lambda: Faults(drop=2), VALUE),
        ("drop NaN", lambda: Faults(drop=NAN), VALUE),
        ("garble a string", lambda: Faults(garble="x"), TYPE),
        ("negative delay_s", lambda: Faults(delay_s=-1), VALUE),
    ],
    "robot.emulator.firmware.Firmware": [
        ("backend None", lambda: Firmware(None), TYPE),
        ("negative seed", lambda: Firmware(BACKEND, seed=-1), VALUE),
        ("faults an int", lambda: Firmware(BACKEND, faults=3), TYPE),
    ],
    "robot.emulator.firmware.Firmware.feed": [
        ("a str", lambda: FIRMWARE.feed("D,0,0\r"), TYPE),
        ("None", lambda: FIRMWARE.feed(None), TYPE),
    ],
    "robot.emulator.firmware.Firmware.execute": [
        ("a str", lambda: FIRMWARE.execute("D,0,0"), TYPE),
    ],
    "robot.emulator.firmware.SimBackend": [
        ("None", lambda: SimBackend(None), TYPE),
    ],
    "robot.emulator.firmware.SimBackend.set_targets": [
        ("NaN", lambda: BACKEND.set_targets(NAN, 0), VALUE),
        ("a string", lambda: BACKEND.set_targets("a", 0), TYPE),
    ],
    "robot.emulator.firmware.SimBackend.set_speeds": [
        ("NaN", lambda: BACKEND.set_speeds(NAN, 0), VALUE),
    ],
    "robot.emulator.firmware.SimBackend.step": [
        ("negative", lambda: BACKEND.step(-1), VALUE),
        ("None", lambda: BACKEND.step(None), TYPE),
    ],
    "robot.emulator.firmware.SimBackend.set_counters": [
        ("inf", lambda: BACKEND.set_counters(math.inf, 0), VALUE),
    ],
    "robot.emulator.terminal.PtyServer": [
        ("firmware None", lambda: PtyServer(None), TYPE),
        ("baudrate 0", lambda: PtyServer(FIRMWARE, baudrate=0), VALUE),
    ],
    "robot.emulator.terminal.serve_pty": [
        ("robot None", lambda: serve_pty(None).__enter__(), TYPE),
        ("negative seed", lambda: serve_pty(SIM, seed=-1).__enter__(), VALUE),
    ],
    "robot.emulator.url.firmware_from_url": [
        ("another scheme", lambda: firmware_from_url("http://x"), VALUE),
        ("None", lambda: firmware_from_url(None), TYPE),
        ("unknown option", lambda: firmware_from_url("khepera-sim://?bogus=1"), VALUE),
        ("unknown arena", lambda: firmware_from_url("khepera-sim://?arena=XIV"), VALUE),
        ("NaN noise", lambda: firmware_from_url("khepera-sim://?noise=nan"), VALUE),
        ("negative seed", lambda: firmware_from_url("khepera-sim://?seed=-1"), VALUE),
    ],
    "robot.emulator.url.is_emulator_url": [
        ("None", lambda: is_emulator_url(None), TYPE),
        ("bytes", lambda: is_emulator_url(b"khepera-sim://"), TYPE),
    ],
    "robot.emulator.url.open_url": [
        ("another scheme", lambda: open_url("bogus://x"), VALUE),
        ("None", lambda: open_url(None), TYPE),
    ],
    "robot.emulator.url.Serial": [
        ("unknown option", lambda: Serial("khepera-sim://?bogus=1"), VALUE),
    ],
    "robot.emulator.url.Serial.read": [
        ("a string size", lambda: PORT.read("x"), TYPE),
        ("negative size", lambda: PORT.read(-1), VALUE),
    ],
    "robot.emulator.url.Serial.write": [
        ("a str", lambda: PORT.write("D,0,0\r"), TYPE),
    ],
    # robot.engine
    "robot.engine.Progress": [
        ("negative total", lambda: engine.Progress(-1, desc="x"), VALUE),
        ("total a string", lambda: engine.Progress("x", desc="x"), TYPE),
    ],
    "robot.engine.Progress.done": [
        ("an int", lambda: engine.Progress(1, desc="x", enabled=False).done(5), TYPE),
    ],
    "robot.engine.execute": [
        ("function None", lambda: engine.execute(None, [], print), TYPE),
        ("calls None", lambda: engine.execute(abs, None, print), TYPE),
        ("on_result None", lambda: engine.execute(abs, [], None), TYPE),
        ("workers 0", lambda: engine.execute(abs, [], print, workers=0), VALUE),
        ("scheduler an int", lambda: engine.execute(abs, [(0, (1,))], print, scheduler=5), TYPE),
    ],
    "robot.engine.import_distributed": [
        ("error not a class", lambda: engine.import_distributed(error=5), TYPE),
    ],
    # robot.evaluation
    "robot.evaluation.accuracy_at": [
        ("scores None", lambda: evaluation.accuracy_at(None, 300), TYPE),
        ("unknown step", lambda: evaluation.accuracy_at([], "soon"), VALUE),
        ("float step", lambda: evaluation.accuracy_at([], 1.5), TYPE),
    ],
    "robot.evaluation.balanced_accuracy": [
        ("unequal lengths", lambda: evaluation.balanced_accuracy([1], [1, 0]), VALUE),
        ("None", lambda: evaluation.balanced_accuracy(None, [1]), TYPE),
    ],
    "robot.evaluation.per_100": [
        ("negative count", lambda: evaluation.per_100(-1, 5), VALUE),
        ("a string", lambda: evaluation.per_100("a", 1), TYPE),
    ],
    "robot.evaluation.score_rows": [
        ("None", lambda: evaluation.score_rows(None), TYPE),
        ("window 0", lambda: evaluation.score_rows([], window=0), VALUE),
        ("unknown learner", lambda: evaluation.score_rows([], learner="bogus"), VALUE),
    ],
    "robot.evaluation.windowed_scores": [
        ("negative n_steps", lambda: evaluation.windowed_scores([], [], [], n_steps=-1), VALUE),
        ("unequal", lambda: evaluation.windowed_scores([1], [1, 1], [1], n_steps=2), VALUE),
        (
            "window a float",
            lambda: evaluation.windowed_scores([], [], [], n_steps=1, window=1.5),
            TYPE,
        ),
    ],
    # robot.routine
    "robot.routine.cautious": [
        ("not callable", lambda: routine.cautious(5), TYPE),
    ],
    "robot.routine.censored_walk": [
        (
            "robot None",
            lambda: routine.censored_walk(None, actions=[(1, 1)], steps=1, predictor=None),
            TYPE,
        ),
        (
            "negative steps",
            lambda: routine.censored_walk(SIM, actions=[(1, 1)], steps=-1, predictor=None),
            VALUE,
        ),
        (
            "no actions",
            lambda: routine.censored_walk(SIM, actions=[], steps=1, predictor=None),
            VALUE,
        ),
        (
            "negative seed",
            lambda: routine.censored_walk(SIM, actions=[(1, 1)], steps=1, predictor=None, seed=-1),
            VALUE,
        ),
        (
            "predictor an int",
            lambda: routine.censored_walk(SIM, actions=[(1, 1)], steps=1, predictor=5),
            TYPE,
        ),
    ],
    "robot.experiment.experiment_arena": [
        ("unknown", lambda: experiment.experiment_arena("XIV"), VALUE),
        ("None", lambda: experiment.experiment_arena(None), TYPE),
    ],
    "robot.experiment.make_robot": [
        ("unknown arena", lambda: experiment.make_robot("XIV"), VALUE),
        ("negative seed", lambda: experiment.make_robot(seed=-1), VALUE),
        ("string seed", lambda: experiment.make_robot(seed="x"), TYPE),
    ],
    "robot.routine.motion_routine": [
        ("robot None", lambda: routine.motion_routine(None, steps=1), TYPE),
        ("negative steps", lambda: routine.motion_routine(SIM, steps=-1), VALUE),
        ("NaN delta", lambda: routine.motion_routine(SIM, steps=1, delta=NAN), VALUE),
        ("eps a string", lambda: routine.motion_routine(SIM, steps=1, eps="x"), TYPE),
        ("negative seed", lambda: routine.motion_routine(SIM, steps=1, seed=-1), VALUE),
        ("no actions", lambda: routine.motion_routine(SIM, steps=1, actions=[]), VALUE),
    ],
    "robot.routine.paper_model": [
        ("actions None", lambda: routine.paper_model(None), TYPE),
        ("an action of three", lambda: routine.paper_model([(1, 1, 1)]), VALUE),
    ],
    "robot.routine.refined_model": [
        ("None", lambda: routine.refined_model(None), TYPE),
    ],
    # robot.faults
    "robot.faults.NoiseBurst": [
        ("stop before start", lambda: faults.NoiseBurst(5, 1, 1.0), VALUE),
        ("negative sd", lambda: faults.NoiseBurst(0, 1, -1.0), VALUE),
        ("sd a string", lambda: faults.NoiseBurst(0, 1, "x"), TYPE),
    ],
    "robot.faults.SimFaults": [
        ("rate 2", lambda: faults.SimFaults(stuck_rate=2), VALUE),
        ("stuck an int", lambda: faults.SimFaults(stuck=5), TYPE),
    ],
    "robot.faults.StuckWheels": [
        ("unknown wheels", lambda: faults.StuckWheels(0, 1, wheels="middle"), VALUE),
        ("float start", lambda: faults.StuckWheels(0.5, 1), TYPE),
    ],
    # robot.gym
    "robot.gym.KheperaEnv": [
        ("unknown arena", lambda: gym.KheperaEnv("XIV"), VALUE),
        ("unknown actions", lambda: gym.KheperaEnv("I", "3d"), VALUE),
        ("unknown counters", lambda: gym.KheperaEnv("I", counters="x"), VALUE),
        ("unknown render mode", lambda: gym.KheperaEnv("I", render_mode="x"), VALUE),
        ("sim an int", lambda: gym.KheperaEnv("I", sim=5), TYPE),
        ("actions a list", lambda: gym.KheperaEnv("I", ["1d"]), TYPE),
        ("counters a set", lambda: gym.KheperaEnv("I", counters={"relative"}), TYPE),
        ("render mode a list", lambda: gym.KheperaEnv("I", render_mode=["rgb_array"]), TYPE),
        ("sim an unknown option", lambda: gym.KheperaEnv("I", sim={"bogus": 1}), VALUE),
    ],
    "robot.gym.KheperaEnv.reset": [
        ("negative seed", lambda: ENV.reset(seed=-1), VALUE),
        ("string seed", lambda: ENV.reset(seed="x"), TYPE),
        ("bool seed", lambda: ENV.reset(seed=True), TYPE),
        ("negative numpy seed", lambda: ENV.reset(seed=np.int64(-1)), VALUE),
    ],
    "robot.gym.KheperaEnv.step": [
        ("out of range", lambda: ENV.step(99), VALUE),
        ("a string", lambda: ENV.step("x"), TYPE),
        ("a bool", lambda: (ENV.reset(seed=0), ENV.step(True)), TYPE),
        ("a numpy bool", lambda: (ENV.reset(seed=0), ENV.step(np.bool_(True))), TYPE),
    ],
    # robot.infrared
    "robot.infrared.InfraredSensors": [
        ("None", lambda: infrared.InfraredSensors(None), TYPE),
    ],
    # robot.khepera
    "robot.protocol.CommandSpec.safe_to_repeat": [
        ("None", lambda: SPEC.safe_to_repeat(None), TYPE),
    ],
    "robot.protocol.encode_command": [
        ("unknown letter", lambda: protocol.encode_command("?"), VALUE),
        ("letter an int", lambda: protocol.encode_command(5), TYPE),
        ("argument out of range", lambda: protocol.encode_command("D", 10**9, 0), VALUE),
        ("float argument", lambda: protocol.encode_command("D", 0.5, 0), TYPE),
    ],
    "robot.protocol.format_reply": [
        ("letter an int", lambda: protocol.format_reply(5), TYPE),
        ("field None", lambda: protocol.format_reply("d", None), TYPE),
    ],
    "robot.protocol.parse_command": [
        ("a str", lambda: protocol.parse_command("D,0,0"), TYPE),
        ("garbage", lambda: protocol.parse_command(b"??"), VALUE),
    ],
    "robot.protocol.parse_reply": [
        ("a str", lambda: protocol.parse_reply("H", "h,1,2\r\n"), TYPE),
        ("garbage", lambda: protocol.parse_reply("H", b"x\r\n"), PROTOCOL),
        ("unknown letter", lambda: protocol.parse_reply("?", b"?\r\n"), VALUE),
    ],
    "robot.protocol.parse_version_reply": [
        ("None", lambda: protocol.parse_version_reply(None), TYPE),
        ("garbage", lambda: protocol.parse_version_reply(b"x\r\n"), PROTOCOL),
    ],
    "robot.protocol.wire_time": [
        ("negative", lambda: protocol.wire_time(-1), VALUE),
        ("baudrate 0", lambda: protocol.wire_time(1, baudrate=0), VALUE),
        ("a string", lambda: protocol.wire_time("x"), TYPE),
    ],
    "robot.khepera.driver.KheperaSerial": [
        ("unknown scheme", lambda: KheperaSerial("bogus://x"), VALUE),
        ("None", lambda: KheperaSerial(None), TYPE),
        ("negative timeout", lambda: KheperaSerial("khepera-sim://", timeout=-1), VALUE),
        ("negative retries", lambda: KheperaSerial("khepera-sim://", retries=-1), VALUE),
        ("unknown timing", lambda: KheperaSerial("khepera-sim://", timing="x"), VALUE),
    ],
    "robot.khepera.driver.KheperaSerial.set_targets": [
        ("NaN", lambda: SERIAL.set_targets(NAN, 0), TYPE),
        ("a string", lambda: SERIAL.set_targets("a", 0), TYPE),
    ],
    "robot.khepera.driver.KheperaSerial.set_speeds": [
        ("NaN", lambda: SERIAL.set_speeds(NAN, 0), TYPE),
        ("too fast", lambda: SERIAL.set_speeds(10**6, 0), VALUE),
    ],
    "robot.khepera.driver.KheperaSerial.set_counters": [
        ("float", lambda: SERIAL.set_counters(0.5, 0), TYPE),
    ],
    "robot.khepera.driver.KheperaSerial.set_led": [
        ("led 9", lambda: SERIAL.set_led(9, 0), VALUE),
        ("led a string", lambda: SERIAL.set_led("x", 0), TYPE),
    ],
    "robot.khepera.driver.KheperaSerial.command_timeout": [
        ("NaN", lambda: SERIAL.command_timeout(NAN, 0), VALUE),
    ],
    "robot.khepera.driver.KheperaSerial.move": [
        ("NaN", lambda: SERIAL.move(NAN, 0), TYPE),
        ("10**12", lambda: SERIAL.move(10**12, 0), VALUE),
        ("a string", lambda: SERIAL.move("x", 0), TYPE),
    ],
    "robot.khepera.driver.open_robot": [
        ("None", lambda: open_robot(None), TYPE),
        ("unknown scheme", lambda: open_robot("bogus://x"), VALUE),
    ],
    # robot.constants
    "robot.constants.ir_value": [
        ("NaN", lambda: constants.ir_value(NAN), VALUE),
        ("a string", lambda: constants.ir_value("x"), TYPE),
    ],
    "robot.constants.profile_time": [
        ("NaN", lambda: constants.profile_time(NAN), VALUE),
        ("speed 0", lambda: constants.profile_time(10, speed=0), VALUE),
        ("None", lambda: constants.profile_time(None), TYPE),
    ],
    # robot.logs
    "robot.logs.LogWriter": [
        ("None", lambda: logs.LogWriter(None), TYPE),
        ("empty path", lambda: logs.LogWriter(""), VALUE),
    ],
    "robot.logs.LogWriter.write": [
        ("None", lambda: _log_writer().write(None), TYPE),
    ],
    "robot.logs.read_log": [
        ("None", lambda: logs.read_log(None), TYPE),
        ("empty path", lambda: logs.read_log(""), VALUE),
    ],
    # robot.pictures, robot.plots
    "robot.pictures.draw": [
        ("sim None", lambda: pictures.draw(None, None), TYPE),
    ],
    "robot.pictures.picture": [
        ("sim None", lambda: pictures.picture(None), TYPE),
        ("negative size", lambda: pictures.picture(SIM, size=(-1, 1)), VALUE),
    ],
    "robot.pictures.response_picture": [
        ("negative seed", lambda: pictures.response_picture(seed=-1), VALUE),
    ],
    "robot.pictures.save_picture": [
        ("empty path", lambda: pictures.save_picture(SIM, ""), VALUE),
        ("sim None", lambda: pictures.save_picture(None, "x.png"), TYPE),
        ("dpi 0", lambda: pictures.save_picture(SIM, "x.png", dpi=0), VALUE),
    ],
    "robot.plots.collisions_figure": [
        ("None", lambda: plots.collisions_figure(None, "x.png"), TYPE),
        ("empty path", lambda: plots.collisions_figure([], ""), VALUE),
    ],
    "robot.plots.learning_figure": [
        ("None", lambda: plots.learning_figure(None, "x.png"), TYPE),
        ("empty path", lambda: plots.learning_figure({}, ""), VALUE),
    ],
    "robot.plots.log_figure": [
        ("None", lambda: plots.log_figure(None, "x.png"), TYPE),
        ("path None", lambda: plots.log_figure([ROW], None), TYPE),
    ],
    # robot.qlearning
    "robot.qlearning.QLearner": [
        ("NaN delta", lambda: qlearning.QLearner(delta=NAN), VALUE),
        ("negative seed", lambda: qlearning.QLearner(delta=1.0, seed=-1), VALUE),
        ("float seed", lambda: qlearning.QLearner(delta=1.0, seed=0.5), TYPE),
        ("alpha 2", lambda: qlearning.QLearner(delta=1.0, alpha=2.0), VALUE),
        ("metric a string", lambda: qlearning.QLearner(delta=1.0, metric="manhattan"), TYPE),
    ],
    "robot.qlearning.QLearner.value": [
        ("unhashable action", lambda: LEARNER.value((0, 0), [1]), TYPE),
    ],
    "robot.qlearning.QLearner.explain": [
        ("state None", lambda: LEARNER.explain(None, (1, 1)), TYPE),
    ],
    "robot.qlearning.QLearner.predict": [
        ("unhashable action", lambda: LEARNER.predict((0, 0), {}), TYPE),
    ],
    "robot.qlearning.QLearner.update": [
        ("NaN reward", lambda: LEARNER.update((0, 0), (1, 1), NAN), VALUE),
        ("string reward", lambda: LEARNER.update((0, 0), (1, 1), "x"), TYPE),
    ],
    "robot.qlearning.reward": [
        ("action a string", lambda: qlearning.reward("x", False), TYPE),
        ("stalled a string", lambda: qlearning.reward((1, 1), "no"), TYPE),
    ],
    # robot.reproduce
    "robot.reproduce.Plan": [
        ("zero seeds", lambda: reproduce.Plan(name="x", seeds=0, steps={"1d": 1}), VALUE),
        ("unknown action set", lambda: reproduce.Plan(name="x", seeds=1, steps={"3d": 1}), VALUE),
        ("steps None", lambda: reproduce.Plan(name="x", seeds=1, steps=None), TYPE),
    ],
    "robot.reproduce.PlanRun": [
        ("unknown kind", lambda: reproduce.PlanRun("bogus", {}, 0), VALUE),
        ("negative seed", lambda: reproduce.PlanRun("learning", {}, -1), VALUE),
    ],
    "robot.reproduce.RunOutcome.curve": [
        ("unknown learner", lambda: OUTCOME.curve("bogus"), VALUE),
    ],
    "robot.reproduce.RunOutcome.from_json": [
        ("None", lambda: reproduce.RunOutcome.from_json(None), TYPE),
        ("empty", lambda: reproduce.RunOutcome.from_json({}), VALUE),
    ],
    "robot.reproduce.reproduce": [
        ("empty out", lambda: reproduce.reproduce("", plan=PLAN), VALUE),
        ("plan None", lambda: reproduce.reproduce("r", plan=None), TYPE),
        ("jobs 0", lambda: reproduce.reproduce("r", plan=PLAN, jobs=0), VALUE),
    ],
    "robot.reproduce.run_one": [
        ("run None", lambda: reproduce.run_one(None, "logs"), TYPE),
        ("empty log_dir", lambda: reproduce.run_one(RUN, ""), VALUE),
    ],
    "robot.reproduce.summary_document": [
        ("None", lambda: reproduce.summary_document(None, PLAN), TYPE),
        ("plan None", lambda: reproduce.summary_document([], None), TYPE),
    ],
    # robot.sim
    "robot.sim.KheperaSim": [
        ("unknown arena", lambda: KheperaSim("XIV"), VALUE),
        ("negative seed", lambda: KheperaSim(seed=-1), VALUE),
        ("float seed", lambda: KheperaSim(seed=0.5), TYPE),
        ("dt 0", lambda: KheperaSim(dt=0), VALUE),
        ("NaN noise", lambda: KheperaSim(noise=NAN), VALUE),
        ("faults an int", lambda: KheperaSim(faults=3), TYPE),
    ],
    "robot.sim.KheperaSim.set_targets": [
        ("NaN", lambda: SIM.set_targets(NAN, NAN), VALUE),
        ("a string", lambda: SIM.set_targets("a", 0), TYPE),
    ],
    "robot.sim.KheperaSim.set_speeds": [
        ("NaN", lambda: SIM.set_speeds(NAN, 0), VALUE),
        ("None", lambda: SIM.set_speeds(None, 0), TYPE),
    ],
    "robot.sim.KheperaSim.set_counters": [
        ("inf", lambda: SIM.set_counters(math.inf, 0), VALUE),
    ],
    "robot.sim.KheperaSim.step": [
        ("negative", lambda: SIM.step(-1), VALUE),
        ("1e9", lambda: SIM.step(1e9), VALUE),
        ("NaN", lambda: SIM.step(NAN), VALUE),
        ("a string", lambda: SIM.step("x"), TYPE),
    ],
    "robot.sim.KheperaSim.command_timeout": [
        ("NaN", lambda: SIM.command_timeout(NAN, 0), VALUE),
    ],
    "robot.sim.KheperaSim.move": [
        ("10**12", lambda: SIM.move(10**12, 0), VALUE),
        ("float", lambda: SIM.move(0.5, 0), TYPE),
    ],
    "robot.sim.KheperaSim.proximity": [
        ("noiseless a string", lambda: SIM.proximity(noiseless="yes"), TYPE),
    ],
    "robot.sim.KheperaSim.set_pose": [
        ("NaN", lambda: SIM.set_pose(NAN, 0, 0), VALUE),
        ("outside", lambda: SIM.set_pose(-500, 0, 0), VALUE),
        ("None", lambda: SIM.set_pose(None, 0, 0), TYPE),
    ],
    "robot.sim.KheperaSim.ray_distances": [
        ("unknown method", lambda: SIM.ray_distances(method="x"), VALUE),
    ],
    # robot.sweep
    "robot.sweep.config.SweepConfig": [
        ("grid None", lambda: SweepConfig(grid=None, seeds=[0], metrics=["m"]), TYPE),
        ("no metrics", lambda: SweepConfig(grid={}, seeds=[0], metrics=[]), VALUE),
    ],
    "robot.sweep.config.SweepConfig.from_mapping": [
        ("None", lambda: SweepConfig.from_mapping(None), TYPE),
        ("empty", lambda: SweepConfig.from_mapping({}), VALUE),
    ],
    "robot.sweep.config.load_config": [
        ("None", lambda: load_config(None), TYPE),
        ("empty path", lambda: load_config(""), VALUE),
        ("root an int", lambda: load_config({}, root=5), TYPE),
    ],
    "robot.sweep.runs.expand": [("None", lambda: expand(None), TYPE)],
    "robot.sweep.runs.run_key": [
        ("params None", lambda: run_key(None, 0), TYPE),
        ("negative seed", lambda: run_key({}, -1), VALUE),
    ],
    "robot.sweep.summary.mean_ci": [
        ("None", lambda: mean_ci(None), TYPE),
        ("level 2", lambda: mean_ci([1.0, 2.0], level=2), VALUE),
        ("strings", lambda: mean_ci(["a", "b"]), TYPE),
    ],
    "robot.sweep.summary.summarize": [
        ("config None", lambda: summarize(None, []), TYPE),
        ("results an int", lambda: summarize(CONFIG, 5), TYPE),
    ],
    "robot.sweep.plot.plot_sensitivity": [
        ("config None", lambda: plot_sensitivity(None, [], "x.png"), TYPE),
        ("empty path", lambda: plot_sensitivity(CONFIG, [], ""), VALUE),
    ],
    "robot.sweep.results.read_results": [
        ("None", lambda: read_results(None), TYPE),
        ("empty path", lambda: read_results(""), VALUE),
    ],
    "robot.sweep.run.run_sweep": [
        ("None", lambda: run_sweep(None), TYPE),
        ("workers 0", lambda: run_sweep(CONFIG, out="unused", workers=0), VALUE),
        ("run an int", lambda: run_sweep(CONFIG, out="unused", run=5), TYPE),
        ("bogus scheduler", lambda: run_sweep(CONFIG, out="unused", scheduler="bogus"), VALUE),
    ],
    # robot.wheels
    "robot.wheels.WheelController": [
        ("speed_limit 0", lambda: wheels.WheelController(speed_limit=0, accel=1, dt=0.01), VALUE),
        ("dt NaN", lambda: wheels.WheelController(speed_limit=1, accel=1, dt=NAN), VALUE),
        ("accel None", lambda: wheels.WheelController(speed_limit=1, accel=None, dt=0.01), TYPE),
    ],
    "robot.wheels.WheelController.set_targets": [
        ("NaN", lambda: WHEELS.set_targets(NAN, 0), VALUE),
    ],
    "robot.wheels.WheelController.set_speeds": [
        ("inf", lambda: WHEELS.set_speeds(math.inf, 0), VALUE),
    ],
    "robot.wheels.WheelController.set_counters": [
        ("a string", lambda: WHEELS.set_counters("a", 0), TYPE),
    ],
    "robot.wheels.WheelController.on_target": [
        ("None", lambda: WHEELS.on_target(None), TYPE),
    ],
    "robot.wheels.WheelController.command": [
        ("None", lambda: WHEELS.command(None), TYPE),
        ("NaN", lambda: WHEELS.command((NAN, 0)), VALUE),
    ],
    "robot.wheels.WheelController.advance": [
        ("NaN", lambda: WHEELS.advance(NAN, 0), VALUE),
    ],
}


def test_every_public_callable_has_a_case() -> None:
    assert_every_callable_has_a_case(
        dict(public_callables(MODULES)),
        CASES,
        NO_BAD_VALUES,
        KNOWN_GAPS,
        globals(),
        package="robot",
    )


def test_the_exempt_ones_take_no_bad_values() -> None:
    assert_exempt_take_no_parameters(dict(public_callables(MODULES)), NO_BAD_VALUES)


ALL_CASES = case_params(CASES)


@pytest.mark.parametrize(("call", "kind"), ALL_CASES)
def test_misuse_raises_the_projects_error(
    call: Callable[[], Any], kind: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)  # nothing a case might write lands in the worktree
    assert_misuse(call, kind, {PROTOCOL: ProtocolError})


ANY_FLOAT = st.floats(allow_nan=True, allow_infinity=True)


@given(left=ANY_FLOAT, right=ANY_FLOAT)
def test_a_sim_command_is_taken_finite_or_refused(left: float, right: float) -> None:
    # Whatever number comes, the simulator either refuses it with its error or
    # holds finite speeds and targets afterwards (never a NaN pose).
    for command in (SIM.set_speeds, SIM.set_targets):
        try:
            command(left, right)
        except SimulationError:
            assert (
                not (math.isfinite(left) and math.isfinite(right)) or max(abs(left), abs(right)) > 1
            )
        else:
            assert all(math.isfinite(v) for v in (*SIM.speeds(), *SIM.targets()))
        SIM.stop()
    x, y, heading = SIM.pose()
    assert all(math.isfinite(v) for v in (x, y, heading))


@given(left=ANY_FLOAT, right=ANY_FLOAT)
def test_a_wheel_command_is_taken_finite_or_refused(left: float, right: float) -> None:
    controller = wheels.WheelController(speed_limit=2000.0, accel=2500.0, dt=0.01)
    finite = math.isfinite(left) and math.isfinite(right)
    try:
        controller.set_targets(left, right)
    except SimulationError:
        assert not finite
    else:
        assert finite and all(math.isfinite(v) for v in controller.command((0.0, 0.0)))
