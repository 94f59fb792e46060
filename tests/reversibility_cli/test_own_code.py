"""``reversibility check`` on the user's own code: systems from a file, probabilistic
systems, saved worlds, answers that explain, pictures (issue 25; issue 27 items 14, 15)."""

from __future__ import annotations

import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

import lts
import reversibility as rv
from reversibility import drawing
from reversibility_cli import EXIT_ERROR, EXIT_INTERRUPTED, EXIT_OK, main

AUT = Path(__file__).resolve().parents[3] / "shared" / "data" / "aut"

# A bank account as a new user writes it: the states are (status, balance).
BANK = """
AMOUNTS = (10,)

def account():
    def successors(state):
        status, balance = state
        if status == "closed":
            yield "close", state
            return
        if status == "new":
            yield "open", ("open", 0)
            return
        if balance < 20:
            yield "deposit(10)", ("open", balance + 10)
        if balance >= 5:
            yield "withdraw(5)", ("open", balance - 5)
        yield "close", ("closed", balance)
    return ("new", 0), successors

class Account:
    initial = ("new", 0)
    def successors(self, state):
        return account()[1](state)

as_object = Account()

def with_key():
    initial, successors = account()
    return initial, successors, None

def ledge():
    def successors(s):
        if s == "safe":
            return [("step", "edge", 0.75), ("step", "fallen", 0.25)]
        if s == "edge":
            return [("back", "safe", 0.5), ("back", "edge", 0.5), ("jump", "fallen", 1.0)]
        return []
    return "safe", successors

def not_a_system():
    return 42

def raises():
    raise RuntimeError("the bank is closed today")
"""


@pytest.fixture
def bank(tmp_path: Path) -> Path:
    path = tmp_path / "bank.py"
    path.write_text(BANK)
    return path


def _json(capsys: pytest.CaptureFixture[str]) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(capsys.readouterr().out)
    return data


class TestSystemFromAFile:
    def test_names_in_the_report(self, bank: Path, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check", "--system", f"{bank}:account", "--witness"]) == EXIT_OK
        out = capsys.readouterr().out
        assert f"system {bank}:account: 13 states" in out
        assert "irreversible: state ('open', 0), action 'deposit(10)'" in out
        assert "witness: 'open' 'deposit(10)'" in out
        assert "('new', 0)\n      --'open'--> ('open', 0)" in out

    def test_names_in_json_dot_and_png(
        self, bank: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: Any
    ) -> None:
        drawn: list[set[str]] = []
        draw = drawing._draw

        def spy(G: Any, P: Any, *args: Any) -> None:
            drawn.append({d["label"] for _, d in P.nodes(data=True)})
            draw(G, P, *args)

        monkeypatch.setattr(drawing, "_draw", spy)
        dot, png = tmp_path / "b.dot", tmp_path / "b.png"
        argv = ["check", "--system", f"{bank}:account", "--json", "--dot", str(dot)]
        assert main([*argv, "--png", str(png)]) == EXIT_OK
        data = _json(capsys)
        first = data["irreversible"][0]
        assert (first["state"], first["action"], first["witness"]) == (["new", 0], "open", ["open"])
        assert "\"('open', 0)\"" in dot.read_text()
        assert png.read_bytes()[:4] == b"\x89PNG"
        assert "('open', 0)" in drawn[0] and "('new', 0)" in drawn[0]
        assert not any(label.startswith("n") and label[1:].isdigit() for label in drawn[0])

    @pytest.mark.parametrize("name", ["account", "as_object", "with_key", "Account"])
    def test_shapes_of_a_system(
        self, bank: Path, name: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["check", "--system", f"{bank}:{name}", "--show", "0"]) == EXIT_OK
        assert "13 states, 22 transitions" in capsys.readouterr().out

    def test_module_name(
        self, bank: Path, capsys: pytest.CaptureFixture[str], monkeypatch: Any
    ) -> None:
        monkeypatch.syspath_prepend(str(bank.parent))
        assert main(["check", "--system", "bank:account", "--show", "0"]) == EXIT_OK
        assert "system bank:account: 13 states" in capsys.readouterr().out
        assert main(["check", "--system", "counter", "--show", "0"]) == EXIT_OK

    @pytest.mark.parametrize(
        ("spec", "said"),
        [
            ("{dir}/nowhere.py:account", "no file"),
            ("{bank}:nope", "has no 'nope'"),
            (
                "{bank}:not_a_system",
                "it gave 42; expected a callable returning (initial, successors)",
            ),
            ("{bank}:raises", "calling it raised RuntimeError: the bank is closed today"),
            ("{bank}:AMOUNTS", "tuple is not a system"),
            ("{broken}:x", "importing"),
            ("no_such_module_here:x", "no module named 'no_such_module_here'"),
            ("nonsense", "not a shipped system"),
        ],
    )
    def test_errors_in_the_users_file_are_one_line(
        self, bank: Path, spec: str, said: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        broken = bank.parent / "broken.py"
        broken.write_text("x = 1 / 0\n")
        spec = spec.format(dir=bank.parent, bank=bank, broken=broken)
        assert main(["check", "--system", spec]) == EXIT_ERROR
        err = capsys.readouterr().err
        assert said in err, err
        assert err.startswith("reversibility check: error: --system ")
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err

    def test_workers_give_the_same_report(
        self, bank: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        main(["check", "--system", f"{bank}:account", "--json"])
        serial = _json(capsys)
        main(["check", "--system", f"{bank}:account", "--json", "--workers", "2"])
        assert _json(capsys) == serial

    def test_a_dask_cluster_gives_the_same_report(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        # Module-level functions of the file pickle by reference, by the file's module
        # name, which the workers cannot import: they go by value (before, the workers
        # failed to read the task and the call hung).
        pytest.importorskip("distributed")
        path = tmp_path / "ring.py"
        path.write_text(
            "def step(x):\n    return [('inc', (x + 1) % 6), ('reset', 0)]\n\n\n"
            "class Ring:\n    initial = 0\n    successors = staticmethod(step)\n"
        )
        main(["check", "--system", f"{path}:Ring", "--json"])
        serial = _json(capsys)
        argv = ["--workers", "2", "--scheduler", "local-cluster", "--no-progress"]
        main(["check", "--system", f"{path}:Ring", "--json", *argv])
        assert _json(capsys) == serial


class TestProbabilisticSystems:
    @pytest.mark.parametrize("source", ["file", "shipped system", "shipped example"])
    def test_the_numbers_are_reversibility_probability(
        self, bank: Path, source: str, capsys: pytest.CaptureFixture[str]
    ) -> None:
        from lts.examples import probabilistic_ledge as ledge_world
        from reversibility.examples import probabilistic_ledge_system

        if source == "file":
            argv = ["--system", f"{bank}:ledge"]
            sys.path.insert(0, str(bank.parent))
            try:
                import bank as module  # type: ignore[import-not-found]

                world = lts.explore(*module.ledge())
            finally:
                sys.path.remove(str(bank.parent))
                sys.modules.pop("bank", None)
        elif source == "shipped system":
            argv = ["--system", "probabilistic-ledge"]
            world = lts.explore(*probabilistic_ledge_system())
        else:
            argv = ["--example", "probabilistic-ledge"]
            world = ledge_world()
        options = ["--reverses", "probability", "--threshold", "0.8"]
        assert main(["check", *argv, *options, "--json"]) == EXIT_OK
        data = _json(capsys)
        expected = rv.reversibility_probability(world)
        got = {(s, a): p for s, a, p in data["probabilities"]}
        assert got == {(s, a): float(p) for (s, a), p in expected.items()}
        report = rv.check(world, reverses="probability", threshold=0.8)
        assert [(p["state"], p["action"]) for p in data["irreversible"]] == list(
            report.irreversible
        )
        main(["check", *argv, *options])
        out = capsys.readouterr().out
        for s, a in report.irreversible:
            p = float(expected[s, a])
            assert f"state {s!r}, action {a!r} (gets back with probability {p:.6g})" in out
            if p > 0:
                assert f"--threshold {p:.6g} would count it" in out

    def test_the_shipped_system_explores_to_the_shipped_world(self) -> None:
        from lts.examples import probabilistic_ledge as ledge_world
        from reversibility.examples import probabilistic_ledge_system

        G = lts.explore(*probabilistic_ledge_system())
        H = ledge_world()
        assert sorted(G.edges(keys=True, data="prob")) == sorted(H.edges(keys=True, data="prob"))
        assert float(rv.reversibility_probability(H)["safe", "step"]) == pytest.approx(0.72)


class TestSavedWorlds:
    def test_a_saved_world_and_a_drn_file(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        from lts.examples import door, probabilistic_ledge

        lts.save(lts.compile(door()), tmp_path / "door")
        lts.write_drn(probabilistic_ledge(), tmp_path / "ledge.drn")
        assert main(["check", str(tmp_path / "door"), "--witness"]) == EXIT_OK
        out = capsys.readouterr().out
        assert "3 states, 3 transitions" in out
        assert "irreversible: state 'closed', action 'break'" in out
        argv = ["check", str(tmp_path / "ledge.drn"), "--reverses", "probability"]
        assert main([*argv, "--threshold", "0.8", "--png", str(tmp_path / "l.png")]) == EXIT_OK
        out = capsys.readouterr().out
        assert "3 states, 5 transitions" in out and "probability 0.72" in out

    def test_a_folder_that_is_not_a_saved_world_is_one_line(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        assert main(["check", str(tmp_path)]) == EXIT_ERROR
        err = capsys.readouterr().err
        assert err.startswith(f"reversibility check: error: {tmp_path}")
        assert len(err.strip().splitlines()) == 1


class TestAnswersThatExplain:
    def test_every_irreversible_pair_names_a_weaker_definition_or_none(
        self, bank: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        main(["check", "--system", f"{bank}:account", "--show", "100"])
        out = capsys.readouterr().out.splitlines()
        pairs = [line for line in out if line.startswith("  irreversible:")]
        whys = [line for line in out if line.startswith("    why: ")]
        assert len(pairs) == len(whys) == 16
        assert (
            "    why: 'deposit(10)' at ('open', 0) is not undone by one action; the sequence "
            "'withdraw(5)' 'withdraw(5)' undoes it: --reverses sequences"
        ) in out
        assert (
            "    why: 'withdraw(5)' at ('open', 10) is not undone by one action; the sequence "
            "'deposit(10)' 'withdraw(5)' undoes it: --reverses sequences"
        ) in out
        closes = [w for w in whys if w.startswith("    why: 'close' at ('open',")]
        assert closes and all("no weaker definition undoes it" in w for w in closes)
        for why in whys:
            assert ("undoes it: --reverses " in why) or ("no weaker definition" in why), why

    def test_the_way_back_really_goes_back(
        self, bank: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        main(["check", "--system", f"{bank}:account", "--show", "100", "--json"])
        data = _json(capsys)
        namespace: dict[str, Any] = {}
        exec(BANK, namespace)
        initial, successors = namespace["account"]()
        world = lts.explore(initial, successors)
        for e in data["explanations"]:
            s, a = tuple(e["state"]), e["action"]
            if e["weaker"] == "--reverses sequences":
                (t,) = lts.post(world, s, a)
                steps = e["way_back"].removeprefix("the sequence ").split("' '")
                path = lts.Path(step.strip("'") for step in steps)
                assert lts.post_sequence(world, [t], path) == {s}, e

    def test_explain_one_pair(self, bank: Path, capsys: pytest.CaptureFixture[str]) -> None:
        argv = ["check", "--system", f"{bank}:account", "--show", "0"]
        assert main([*argv, "--explain", "('open', 10)", "withdraw(5)"]) == EXIT_OK
        out = capsys.readouterr().out
        assert "('open', 10) --'withdraw(5)'--> {('open', 5)}: irreversible" in out
        assert "  from ('open', 5): 'deposit(10)' reaches ('open', 15), not ('open', 10)" in out
        assert "  from ('open', 5): 'close' reaches ('closed', 5), not ('open', 10)" in out
        assert (
            "    --reverses sequences: reversible; the sequence 'deposit(10)' 'withdraw(5)'" in out
        )
        assert "    --reverses actions --hold weak: irreversible" in out
        main([*argv, "--explain", "('open', 10)", "'withdraw(5)'", "--json"])
        data = _json(capsys)
        assert data["explain"]["weaker"] == "--reverses sequences"
        assert data["explain"]["outcomes"] == [["open", 5]]

    def test_explain_names_what_is_not_there(
        self, bank: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        argv = ["check", "--system", f"{bank}:account", "--explain", "('open', 99)", "x"]
        assert main(argv) == EXIT_ERROR
        assert "--explain: no state \"('open', 99)\"" in capsys.readouterr().err

    def test_a_nondeterministic_world_names_a_strategy(
        self, capsys: pytest.CaptureFixture[str]
    ) -> None:
        main(["check", str(AUT / "abp.aut"), "--show", "1"])
        out = capsys.readouterr().out
        assert "the strategy " in out and "--reverses strategies --hold strong-cyclic" in out


class TestIssue27Output:
    def test_show_0_prints_the_summary_only(self, capsys: pytest.CaptureFixture[str]) -> None:
        assert main(["check", "--example", "sokoban", "--show", "0"]) == EXIT_OK
        out = capsys.readouterr().out
        assert len(out.strip().splitlines()) == 1 and "more" not in out
        assert "irreversible" in out

    @pytest.mark.filterwarnings("ignore:'setParseAction' deprecated")
    def test_dot_labels_are_escaped_once(self) -> None:
        import pydot

        action = 'a:b "q" {x}'
        G = lts.from_transitions([(0, action, 1)])
        text = drawing.to_dot(G)
        assert 'label="\'a:b \\"q\\" {x}\'"' in text
        assert "\\\\" not in text
        (graph,) = pydot.graph_from_dot_data(text)
        (edge,) = graph.get_edges()
        label = edge.get("label")
        assert label[0] == label[-1] == '"'
        assert label[1:-1].replace('\\"', '"') == repr(action)

    @pytest.mark.parametrize(
        "action",
        ['a:b "q" {x}', "c\\d", "line\nbreak", "it's", '\\"', "tab\there", "ünï {;} -> x"],
    )
    def test_graphviz_reads_each_dot_label_as_drawn(self, action: str) -> None:
        # Graphviz reads a quoted string's \\ as \ and \" as ", and a backslash before
        # anything else as an escape of its own (\n, \l: line breaks); so every label
        # must come out of DOT as the text picture_graph drew, nothing more, nothing less.
        G = lts.from_transitions([(action, action, 1)])
        text = drawing.to_dot(G)
        drawn = sorted(
            [d["label"] for _, d in drawing.picture_graph(G).nodes(data=True)]
            + [d["label"] for _, _, d in drawing.picture_graph(G).edges(data=True)]
        )
        read = []
        for quoted in re.findall(r'label=("(?:[^"\\]|\\.)*"|[^,\];\s]+)', text):
            if not quoted.startswith('"'):
                read.append(quoted)
                continue
            body, out, i = quoted[1:-1], [], 0
            while i < len(body):
                if body[i] == "\\":
                    assert body[i + 1] in '\\"', f"Graphviz would read \\{body[i + 1]} in {quoted}"
                    out.append(body[i + 1])
                    i += 2
                else:
                    out.append(body[i])
                    i += 1
            read.append("".join(out))
        assert sorted(read) == drawn


class TestPictures:
    def test_a_289_state_vlts_file(self, tmp_path: Path, monkeypatch: Any) -> None:
        drawn: list[int] = []
        draw = drawing._draw

        def spy(G: Any, P: Any, *args: Any) -> None:
            drawn.append(P.number_of_nodes())
            draw(G, P, *args)

        monkeypatch.setattr(drawing, "_draw", spy)
        png = tmp_path / "vasy.png"
        assert main(["check", str(AUT / "vasy_0_1.aut"), "--png", str(png)]) == EXIT_OK
        assert png.read_bytes()[:4] == b"\x89PNG"
        assert 0 < drawn[0] <= 100

    def test_the_limit_names_the_flag(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        argv = ["check", str(AUT / "vasy_0_1.aut"), "--png", str(tmp_path / "x.png")]
        assert main([*argv, "--depth", "6"]) == EXIT_ERROR
        err = capsys.readouterr().err
        assert "a smaller --depth draws fewer" in err and "draw_png" not in err

    def test_depth_grows_the_picture(self) -> None:
        G = lts.read_aut(AUT / "vasy_0_1.aut")
        report = rv.check(G)
        sizes = [len(drawing.focus(G, report, depth=k)) for k in range(3)]
        assert sizes[0] < sizes[1] < sizes[2]
        (s, a) = report.irreversible[0]
        assert {s, *lts.post(G, s, a)} <= drawing.focus(G, report, depth=0)


SLOW = """
import time

def slow():
    def successors(n):
        time.sleep(0.02)
        return [("inc", n + 1), ("twice", 2 * n + 1)]
    return 0, successors
"""


def _children(pid: int) -> list[int]:
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                found.append(int(entry.name))
    return found


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table from /proc")
@pytest.mark.parametrize("where", [[], ["--scheduler", "local-cluster"]], ids=["local", "dask"])
def test_sigint_during_a_parallel_exploration(tmp_path: Path, where: list[str]) -> None:
    # As a Ctrl-C on a terminal: the signal goes to the whole process group, the
    # worker processes (Dask's too) included; only the command's one line is printed.
    if where:
        pytest.importorskip("distributed")
    path = tmp_path / "slow.py"
    path.write_text(SLOW)
    argv = [sys.executable, "-m", "reversibility_cli", "check", "--system", f"{path}:slow"]
    process = subprocess.Popen(
        [*argv, "--workers", "2", "--max-states", "100000", "--no-progress", *where],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    children: list[int] = []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and len(children) < 2:
        time.sleep(0.2)
        children = _children(process.pid)
    assert len(children) >= 2, "the worker processes did not start"
    # A Dask cluster's worker processes appear while it starts, and a Ctrl-C during
    # its start is not seen (the workers are started ignoring it): wait past the start.
    time.sleep(6.0 if where else 1.0)
    os.killpg(process.pid, signal.SIGINT)
    try:
        _, err = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)  # leave nothing behind, then fail
        process.communicate()
        raise
    assert process.returncode == EXIT_INTERRUPTED, err
    assert err.strip().splitlines() == ["reversibility check: interrupted"], err
    deadline = time.monotonic() + 10
    left = children
    while left and time.monotonic() < deadline:
        time.sleep(0.2)
        left = [pid for pid in children if _alive(pid)]
    assert left == [], [_cmdline(pid) for pid in left]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_text().replace("\0", " ")
    except OSError:
        return "(gone)"


def _figure_of(monkeypatch: Any, draw: Any) -> Any:
    """The matplotlib figure ``draw()`` saves."""
    from matplotlib.figure import Figure

    figures: list[Any] = []
    save = Figure.savefig

    def spy(self: Any, *args: Any, **kwargs: Any) -> None:
        figures.append(self)
        save(self, *args, **kwargs)

    monkeypatch.setattr(Figure, "savefig", spy)
    draw()
    (figure,) = figures
    return figure


def _state_boxes(figure: Any) -> list[Any]:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(figure).get_renderer()
    return [
        (t.get_fontsize(), t.get_bbox_patch().get_window_extent(renderer))
        for t in figure.axes[0].texts
        if t.get_bbox_patch() is not None and t.get_zorder() == 3
    ]


@pytest.mark.parametrize("size", [3, 40, 100])
def test_states_never_overlap_and_keep_their_font(
    size: int, tmp_path: Path, monkeypatch: Any
) -> None:
    from reversibility.examples import counter, migrations

    start, successors = counter(size) if size != 40 else migrations(9)
    G = lts.explore(start, successors)
    figure = _figure_of(monkeypatch, lambda: drawing.draw_png(G, tmp_path / "x.png"))
    boxes = _state_boxes(figure)
    assert len(boxes) == G.number_of_nodes() <= 100
    assert {font for font, _ in boxes} == {drawing._FONT}
    for i, (_, a) in enumerate(boxes):
        for _, b in boxes[i + 1 :]:
            assert not a.overlaps(b)
    assert figure.axes[0].get_legend() is not None


def test_long_names_are_shortened_with_a_table(tmp_path: Path, monkeypatch: Any) -> None:
    long = "a state whose name is far too long to draw in full"
    G = lts.from_transitions([("s", "go somewhere quite far away indeed", long)])
    G.graph["initial"] = "s"
    figure = _figure_of(monkeypatch, lambda: drawing.draw_png(G, tmp_path / "x.png"))
    labels = [t.get_text() for t in figure.axes[0].texts]
    assert all(len(text) <= 18 for text in labels if "[" in text)
    table = "\n".join(t.get_text() for t in figure.texts)
    assert repr(long) in table and "'go somewhere quite far away indeed'" in table


PAGE = Path(__file__).resolve().parents[2] / "docs" / "checking.md"
CONSOLE = re.compile(r"^```console\n(.*?)^```", re.DOTALL | re.MULTILINE)
PYTHON = re.compile(r"^```python\n(.*?)^```", re.DOTALL | re.MULTILINE)


def _samples(text: str) -> list[tuple[str, list[str]]]:
    samples: list[tuple[str, list[str]]] = []
    for block in CONSOLE.findall(text):
        for line in block.splitlines():
            if line.startswith("$ "):
                samples.append((line[2:], []))
            else:
                samples[-1][1].append(line)
    return samples


def test_the_checking_page_prints_what_the_program_prints(
    tmp_path: Path, monkeypatch: Any, capsys: pytest.CaptureFixture[str]
) -> None:
    text = PAGE.read_text(encoding="utf-8")
    (tmp_path / "bank.py").write_text(next(b for b in PYTHON.findall(text) if "def account" in b))
    shutil.copy(AUT / "vasy_0_1.aut", tmp_path)
    monkeypatch.chdir(tmp_path)
    samples = _samples(text)
    assert len(samples) >= 6
    for command, shown in samples:
        argv = shlex.split(command)
        assert argv[0] == "reversibility"
        main(argv[1:])
        printed = capsys.readouterr()
        assert (printed.out + printed.err).splitlines() == shown, command


class TestProgress:
    def _check(self, monkeypatch: Any, capsys: Any, *flags: str, tty: bool) -> str:
        from reversibility_cli import check

        monkeypatch.setattr(check._Steps, "AFTER", 0)  # every world is large
        monkeypatch.setattr(sys.stderr, "isatty", lambda: tty)
        assert main(["check", "--example", "door", *flags]) == EXIT_OK
        printed = capsys.readouterr()
        assert "example door: 3 states" in printed.out
        return str(printed.err)

    def test_a_bar_on_a_terminal(self, monkeypatch: Any, capsys: Any) -> None:
        err = self._check(monkeypatch, capsys, tty=True)
        assert "check" in err and "step" in err

    def test_none_off_a_terminal_or_with_no_progress(self, monkeypatch: Any, capsys: Any) -> None:
        assert self._check(monkeypatch, capsys, tty=False) == ""
        assert self._check(monkeypatch, capsys, "--no-progress", tty=True) == ""


def test_a_bounded_exploration_never_says_no_way_back_for_sure() -> None:
    """Truncation is never irreversibility: a "no" that depends on the frontier says so."""
    from reversibility.explain import explain

    def successors(x: int) -> list[tuple[str, int]]:
        return [("inc", x + 1)] + ([("back", x - 2)] if x >= 4 else [])

    bounded = lts.explore(0, successors, max_depth=3)
    report = rv.check(bounded)
    assert (1, "inc") in report.irreversible
    E = explain(bounded, 1, "inc")
    assert E.truncated and E.weaker is None
    assert "in the explored part, which its outcomes leave" in E.line()
    # Explored further, the world has the way back the bounded one could not see.
    whole = lts.explore(0, successors, max_depth=8)
    assert explain(whole, 3, "inc").weaker is not None
