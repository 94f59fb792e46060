"""Fuzzing every reader of ``lts``: whatever comes in, only the project's errors go out.

* :func:`lts.read_aut`, both the graph and the compiled (fast) reader, from
  bytes, text and paths: random bytes, random token soups and mutated valid
  files give a world or an :class:`~lts.LtsFormatError` naming a line of the
  input, never another exception.
* :func:`lts.from_gymnasium` on P tables: random nested values and
  well-shaped tables with random entries give a world or a
  :class:`~lts.ReversibilityError`.

Hypothesis shrinks a failure towards a short input; ``tests/conftest.py``
chooses the profile.
"""

from __future__ import annotations

import contextlib
import io
import math

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import lts
from lts.errors import LtsFormatError, ReversibilityError

# --------------------------------------------------------------------------
# read_aut


def read_everyway(data: bytes, tmp_path_factory=None) -> None:
    """Read ``data`` with both readers from bytes and text; only LtsFormatError may come out."""
    n_lines = data.count(b"\n") + 1
    text = data.decode("utf-8", "surrogateescape")
    results = []
    for compiled in (False, True):
        for source in (io.BytesIO(data), io.StringIO(text)):
            try:
                W = lts.read_aut(source, compiled=compiled)
            except LtsFormatError as err:
                assert isinstance(err.line, int), repr(err)
                assert 1 <= err.line <= n_lines, (str(err), n_lines)
                results.append(("error", err.line))
            else:
                if compiled:
                    assert isinstance(W, lts.CompiledLTS)
                    results.append(("world", W.n_states, W.n_transitions))
                else:
                    assert isinstance(W, nx.MultiDiGraph)
                    results.append(("world", W.number_of_nodes(), W.number_of_edges()))
    # The two readers and the two kinds of source agree on what the input is.
    assert len(set(results)) == 1, results


TOKENS = st.sampled_from(
    [
        "des",
        "(",
        ")",
        ",",
        '"',
        " ",
        "\t",
        "\n",
        "\r\n",
        "\r",
        "0",
        "1",
        "2",
        "17",
        "2147483647",
        "2147483648",
        "9" * 25,
        "a",
        "i",
        "tau",
        "é",
        "\x00",
        "\ufeff",
        "-1",
        "+1",
        "1e3",
    ]
)


@st.composite
def token_soups(draw):
    """Inputs near the grammar: a header-like start, then tokens; shrinks to short soups."""
    start = draw(st.sampled_from(["", "des (0, 1, 2)\n", "des (0, 3, 3)\n", "des ("]))
    return (start + "".join(draw(st.lists(TOKENS, max_size=40)))).encode("utf-8")


@st.composite
def valid_files(draw):
    """A valid .aut file as bytes; shrinks towards few states and lines."""
    n = draw(st.integers(1, 5))
    state = st.integers(0, n - 1)
    labels = st.sampled_from(["a", "i", '"b c"', '"x, (y)"', "tau", '"é"'])
    rows = draw(st.lists(st.tuples(state, labels, state), max_size=6))
    lines = [f"des ({draw(state)}, {len(rows)}, {n})"]
    lines += [f"({s}, {a}, {t})" for s, a, t in rows]
    return ("\n".join(lines) + "\n").encode("utf-8")


@st.composite
def mutated_files(draw):
    """A valid file with a few bytes inserted, deleted, replaced or the end cut off."""
    raw = bytearray(draw(valid_files()))
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(raw)))
        op = draw(st.sampled_from(["insert", "delete", "replace", "cut", "digits"]))
        byte = draw(st.integers(0, 255))
        if op == "insert":
            raw[i:i] = bytes([byte])
        elif op == "delete":
            del raw[i : i + 1]
        elif op == "replace" and i < len(raw):
            raw[i] = byte
        elif op == "cut":
            del raw[i:]
        elif op == "digits":
            raw[i:i] = b"9" * draw(st.integers(1, 30))
    return bytes(raw)


class TestReadAutFuzz:
    @given(st.binary(max_size=200))
    def test_random_bytes(self, data):
        read_everyway(data)

    @given(st.binary(max_size=120))
    def test_random_bytes_after_a_valid_header(self, data):
        read_everyway(b"des (0, 2, 3)\n" + data)

    @given(token_soups())
    def test_token_soups(self, data):
        read_everyway(data)

    @given(mutated_files())
    def test_mutated_valid_files(self, data):
        read_everyway(data)

    @given(valid_files())
    def test_valid_files_read(self, data):
        read_everyway(data)
        lts.read_aut(io.BytesIO(data), compiled=True)  # and raise nothing

    @settings(max_examples=20, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(data=mutated_files())
    def test_mutated_files_from_a_path(self, tmp_path, data):
        path = tmp_path / "fuzz.aut"
        path.write_bytes(data)
        for compiled in (False, True):
            try:
                lts.read_aut(path, compiled=compiled)
            except LtsFormatError as err:
                assert isinstance(err.line, int)


# --------------------------------------------------------------------------
# from_gymnasium

SCALARS = (
    st.none()
    | st.booleans()
    | st.integers(-3, 5)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=2)
    | st.just(math.nan)
)
VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.tuples(inner, inner, inner, inner)
        | st.dictionaries(st.integers(0, 3) | st.text(max_size=1), inner, max_size=3)
    ),
    max_leaves=12,
)


@st.composite
def shaped_tables(draw):
    """P tables of the right shape whose entries may be anything; shrinks to small tables."""
    n = draw(st.integers(1, 3))
    entry = st.one_of(
        st.tuples(
            st.floats(0, 1) | SCALARS,
            st.integers(0, n) | SCALARS,
            st.floats(-2, 2) | SCALARS,
            st.booleans() | SCALARS,
        ),
        VALUES,
    )
    return {
        s: {a: draw(st.lists(entry, max_size=3)) for a in range(draw(st.integers(0, 2)))}
        for s in range(n)
    }


def build(table):
    try:
        G = lts.from_gymnasium(table)
    except ReversibilityError as err:
        assert str(err)
        return None
    assert isinstance(G, nx.MultiDiGraph)
    for _, _, data in G.edges(data=True):
        assert 0.0 < data["prob"] <= 1.0 + 1e-9 and math.isfinite(data["reward"])
    return G


class TestFromGymnasiumFuzz:
    @given(VALUES)
    def test_random_values(self, table):
        build(table)

    @given(shaped_tables())
    def test_shaped_tables_with_random_entries(self, table):
        build(table)

    @given(shaped_tables(), st.sampled_from([None, 0, 1, [0], "x", math.nan]))
    def test_initial_states(self, table, initial):
        with contextlib.suppress(ReversibilityError):
            lts.from_gymnasium(table, initial=initial)
