"""Tests for the ``.aut`` reader and writer (lts.aut, SPEC §7)."""

from __future__ import annotations

import io
import re
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lts
import reversibility_cli as cli
from lts import _autgrammar, _autstream, aut, examples, strategies
from lts.errors import LtsError, LtsFormatError

HEADER = re.compile(r"\s*des\s*\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)")


def read_text(text: str, **options):
    return lts.read_aut(io.StringIO(text), **options)


def edges(G: nx.MultiDiGraph) -> set[tuple[object, object, object]]:
    return {(s, a, t) for s, t, a in G.edges(keys=True)}


def shared_files(shared_data: Path) -> list[Path]:
    files = sorted((shared_data / "aut").glob("*.aut"))
    assert files, f"no .aut files in {shared_data / 'aut'}"
    return files


def parse_both(data: bytes):
    """The fast and the reference parse of ``data`` (the reference may raise)."""
    header = _autgrammar.parse_header(data)
    return _autgrammar.parse_vectorised(data, header), _autgrammar.parse_reference(data, header)


def assert_same_parse(fast, slow) -> None:
    assert np.array_equal(fast.src, slow.src)
    assert np.array_equal(fast.act, slow.act)
    assert np.array_equal(fast.dst, slow.dst)
    assert fast.labels == slow.labels


# --------------------------------------------------------------------------
# the shared files (VLTS and mCRL2)


class TestSharedFiles:
    def test_every_file_reads_with_the_counts_of_its_header(self, shared_data):
        for path in shared_files(shared_data):
            first = path.read_text().split("\n", 1)[0]
            initial, n_transitions, n_states = map(int, HEADER.match(first).groups())
            C = lts.read_aut(path, compiled=True)
            assert C.n_states == n_states, path.name
            assert C.n_transitions + C.duplicates == n_transitions, path.name
            assert C.graph["initial"] == initial
            G = lts.read_aut(path)
            assert G.number_of_nodes() == n_states
            assert G.number_of_edges() + G.graph["duplicates"] == n_transitions
            assert set(G.nodes) == set(range(n_states))

    def test_the_fast_path_reads_the_files_as_the_reference_parser_does(self, shared_data):
        for path in shared_files(shared_data):
            fast, slow = parse_both(path.read_bytes())
            if path.name != "selfloops.aut":  # its lines end in 20+ blanks
                assert fast is not None, path.name
                assert_same_parse(fast, slow)

    def test_every_file_round_trips_through_write_aut(self, shared_data, tmp_path):
        for path in shared_files(shared_data):
            G = lts.read_aut(path)
            out = tmp_path / path.name
            numbering = lts.write_aut(G, out)
            assert numbering == {s: s for s in G.nodes}  # 0..n-1 with initial 0 keep numbers
            H = lts.read_aut(out)
            assert edges(H) == edges(G), path.name
            assert set(H.nodes) == set(G.nodes)
            assert H.graph["initial"] == G.graph["initial"] == 0
            assert H.graph["internal"] == G.graph["internal"]
            assert H.graph["duplicates"] == 0

    def test_the_repeated_lines_of_vasy_5_9_are_counted(self, shared_data):
        path = shared_data / "aut" / "vasy_5_9.aut"
        lines = path.read_text().splitlines()[1:]
        C = lts.read_aut(path, compiled=True)
        assert C.duplicates == len(lines) - len(set(lines)) == 284
        assert C.graph["duplicates"] == 284

    def test_abp_records_its_internal_label_without_renaming_it(self, shared_data):
        G = lts.read_aut(shared_data / "aut" / "abp.aut")
        assert G.graph["internal"] == frozenset({"i"})
        assert "i" in lts.actions(G)
        assert "c2(d1, true)" in lts.actions(G)

    def test_the_command_line_checks_a_shared_file(self, shared_data, capsys):
        path = shared_data / "aut" / "abp.aut"
        assert cli.main(["check", str(path)]) == 0
        out = capsys.readouterr().out
        assert f"{path}: 74 states, 92 transitions" in out

    def test_the_command_line_reports_a_format_error_with_its_line(self, tmp_path, capsys):
        path = tmp_path / "bad.aut"
        path.write_text("des (0,2,2)\n(0,a,1)\n(1,a,5)\n")
        assert cli.main(["check", str(path)]) == cli.EXIT_ERROR
        err = capsys.readouterr().err
        assert "line 3: the target state 5 is out of range" in err


# --------------------------------------------------------------------------
# the format


class TestReadAut:
    def test_quoted_labels_hold_commas_parentheses_and_blanks(self):
        G = read_text('des (0,2,2)\n(0,"c2(d1, true)",1)\n(1,"  spaced out  ",0)\n')
        assert edges(G) == {(0, "c2(d1, true)", 1), (1, "  spaced out  ", 0)}

    def test_a_bare_label_loses_its_surrounding_blanks_only(self):
        G = read_text("des (0,2,2)\n(0,  G !TRUE  ,1)\n(1,a(b),0)\n")
        assert edges(G) == {(0, "G !TRUE", 1), (1, "a(b)", 0)}

    def test_quoted_and_bare_spellings_are_one_label(self):
        G = read_text('des (0,2,1)\n(0,"a",0)\n(0,a,0)\n')
        assert edges(G) == {(0, "a", 0)}
        assert G.graph["duplicates"] == 1

    def test_a_quote_inside_a_quoted_label_ends_at_the_last_quote(self):
        G = read_text('des (0,1,2)\n(0,"say "hi", then (go)",1)\n')
        assert edges(G) == {(0, 'say "hi", then (go)', 1)}

    def test_blanks_anywhere_between_tokens(self):
        G = read_text(' \tdes\t( 0 ,\t1 , 2 )  \n\t ( 1\t,  "a"\t , 0 )\t \n')
        assert edges(G) == {(1, "a", 0)}

    def test_crlf_a_missing_final_newline_and_trailing_blank_lines(self):
        for text in (
            "des (0,1,2)\r\n(0,a,1)\r\n",
            "des (0,1,2)\n(0,a,1)",
            "des (0,1,2)\n(0,a,1)\n\n  \r\n\n",
            "\ufeffdes (0,1,2)\n(0,a,1)\n",  # a byte order mark
            "des (0,1,2)\n(0,a,1)" + " \r\n" * 5000,  # more blank lines than one look-back
        ):
            assert edges(read_text(text)) == {(0, "a", 1)}, repr(text)

    def test_the_header_alone_is_a_world_of_isolated_states(self):
        G = read_text("des (2,0,3)")
        assert sorted(G.nodes) == [0, 1, 2] and G.number_of_edges() == 0
        assert G.graph["initial"] == 2

    def test_empty_and_unicode_labels(self):
        G = read_text('des (0,2,1)\n(0,"",0)\n(0,"λ→μ",0)\n')
        assert edges(G) == {(0, "", 0), (0, "λ→μ", 0)}

    def test_internal_labels_follow_tau(self):
        text = "des (0,3,1)\n(0,i,0)\n(0,tau,0)\n(0,a,0)\n"
        assert read_text(text).graph["internal"] == frozenset({"i", "tau"})
        assert read_text(text, tau=("a",)).graph["internal"] == frozenset({"a"})
        assert read_text(text, tau=()).graph["internal"] == frozenset()

    def test_tau_must_be_a_collection_of_labels(self):
        with pytest.raises(LtsError, match="collection of labels"):
            read_text("des (0,0,1)", tau="tau")
        with pytest.raises(LtsError, match="label strings"):
            read_text("des (0,0,1)", tau=(1,))

    def test_sources_path_string_text_and_binary_files(self, tmp_path):
        text = "des (0,1,2)\n(0,a,1)\n"
        path = tmp_path / "w.aut"
        path.write_text(text)
        for source in (path, str(path), io.StringIO(text), io.BytesIO(text.encode())):
            assert edges(lts.read_aut(source)) == {(0, "a", 1)}
        with path.open() as f:
            assert edges(lts.read_aut(f)) == {(0, "a", 1)}
        with pytest.raises(LtsError, match="expected a path or a file object"):
            lts.read_aut(42)

    def test_compiled_gives_the_compiled_form_of_the_graph(self):
        text = 'des (1,4,3)\n(1,b,2)\n(0,"a",1)\n(1,b,2)\n(2,a,0)\n'
        C = read_text(text, compiled=True)
        assert isinstance(C, lts.CompiledLTS)
        assert C.states == [0, 1, 2] and C.actions == ["b", "a"]
        assert C.duplicates == 1 and C.graph["initial"] == 1
        assert (
            edges(C.to_graph()) == edges(read_text(text)) == {(1, "b", 2), (0, "a", 1), (2, "a", 0)}
        )

    def test_states_beyond_the_int64_range_are_out_of_range_not_overflow(self):
        with pytest.raises(LtsFormatError, match="out of range") as err:
            read_text("des (0,1,2)\n(0,a,123456789012345678901234567890)\n")
        assert err.value.line == 2


# Hand-written malformed inputs: (text, line, a fragment of the message).
MALFORMED = [
    ("", 1, "expected the header"),
    ("(0,a,1)\n", 1, "expected the header"),
    ("des 0,1,2)\n", 1, "expected '(' after 'des'"),
    ("des (0,1)\n", 1, "',' after the number of transitions"),
    ("des (0,1,2\n(0,a,1)\n", 1, "')' to close the header"),
    ("des (0,1,2) x\n(0,a,1)\n", 1, "the end of the line"),
    ("des (0,1,0)\n", 1, "initial state 0 is out of range"),
    ("des (5,1,2)\n(0,a,1)\n", 1, "initial state 5 is out of range"),
    ("des (0,2,2)\n(0,a,1)\n", 1, "declares 2 transitions, but the file holds 1"),
    ("des (0,1,2)\n(0,a,1)\n(1,a,0)\n", 3, "beyond the 1 the header declares"),
    ("des (0,2,2)\n(0,a,1)\n(1,a,0", 3, "')' to close the transition"),
    ("des (0,2,2)\n(0,a,1)\n(1,a,", 3, "the target state number"),
    ("des (0,2,2)\n\n(0,a,1)\n(1,a,0)\n", 2, "got a blank line"),
    ("des (0,1,2)\n0,a,1)\n", 2, "'(' to open a transition"),
    ("des (0,1,2)\n(x,a,1)\n", 2, "the source state number"),
    ("des (0,1,2)\n(0 a,1)\n", 2, "',' after the source state"),
    ("des (0,1,2)\n(0,,1)\n", 2, "a label, quoted or bare"),
    ("des (0,1,2)\n(0,a 1)\n", 2, "',' after the label"),
    ('des (0,1,2)\n(0,"a,1)\n', 2, "closing '\"'"),
    ('des (0,1,2)\n(0,a"b",1)\n', 2, "must be quoted"),
    ("des (0,1,2)\n(0,a,1))\n", 2, "the end of the line"),
    ("des (0,1,2)\n(0,a,1\r)\n", 2, "carriage return"),
    ("des (0,1,2)\n(0,a,2)\n", 2, "target state 2 is out of range"),
    ("des (0,2,2)\n(0,a,1)\n(7,a,0)\n", 3, "source state 7 is out of range"),
    ("des (0,1,2)\n(0,a,-1)\n", 2, "the target state number"),
    ("des (0,1,2)\n(0,a,1,2)\n", 2, "')' to close the transition"),
]


class TestMalformed:
    @pytest.mark.parametrize(("text", "line", "fragment"), MALFORMED)
    def test_each_names_its_line_and_what_was_expected(self, text, line, fragment):
        for compiled in (False, True):
            with pytest.raises(LtsFormatError) as err:
                read_text(text, compiled=compiled)
            assert err.value.line == line, str(err.value)
            assert fragment in str(err.value)
            assert str(err.value).startswith(f"line {line}: ")

    def test_a_label_that_is_not_utf8(self):
        with pytest.raises(LtsFormatError, match="UTF-8") as err:
            lts.read_aut(io.BytesIO(b'des (0,2,2)\n(0,a,1)\n(1,"\xff",0)\n'))
        assert err.value.line == 3

    def test_a_lone_surrogate_in_a_text_file_object(self):
        with pytest.raises(LtsFormatError, match="UTF-8") as err:
            read_text('des (0,1,1)\n(0,"\udcff",0)\n')
        assert err.value.line == 2

    def test_format_errors_are_value_errors_of_the_hierarchy(self):
        with pytest.raises(ValueError):
            read_text("des")
        with pytest.raises(lts.ReversibilityError):
            read_text("des")


# --------------------------------------------------------------------------
# property tests

BLANKS = st.sampled_from(["", "", " ", "\t", "  "])
LABEL_CHARS = st.characters(blacklist_characters="\r\n", blacklist_categories=("Cs",))
LABELS = st.one_of(
    st.sampled_from(["i", "tau", "a", "G !TRUE", "r1(d1, true)", 'x"y']),
    st.text(LABEL_CHARS, max_size=6),
    st.text(LABEL_CHARS, min_size=30, max_size=40),  # beyond the 32 bytes compared as words
)
BARE = re.compile(r'[^",\s](?:[^",\r\n]*[^",\s])?')


@st.composite
def aut_texts(draw, *, min_rows=0):
    """A valid .aut text with its expected world; shrinks towards few short lines."""
    n_states = draw(st.integers(1, 6))
    state = st.integers(0, n_states - 1)
    rows = draw(st.lists(st.tuples(state, LABELS, state), min_size=min_rows, max_size=8))
    initial = draw(state)
    newline = draw(st.sampled_from(["\n", "\r\n"]))

    def blank() -> str:
        return draw(BLANKS)

    lines = [f"{blank()}des{blank()}({blank()}{initial},{len(rows)}{blank()},{n_states})"]
    for s, a, t in rows:
        label = a if BARE.fullmatch(a) and draw(st.booleans()) else f'"{a}"'
        lines.append(
            f"{blank()}({blank()}{s}{blank()},{blank()}{label}{blank()},{blank()}{t}"
            f"{blank()}){blank()}"
        )
    text = newline.join(lines) + draw(st.sampled_from(["", newline, newline + " " + newline]))
    return text, n_states, initial, set(rows)


def mutate(text: str, data: st.DataObject) -> str:
    kinds = st.sampled_from(["delete", "insert", "replace", "truncate"])
    ops = data.draw(st.lists(kinds, min_size=1, max_size=3))
    chars = st.sampled_from(list('(),"\n\r \t0123456789ai\x00é')) | st.characters()
    for op in ops:
        # Counted from either end, since small integers are drawn more often.
        i = data.draw(st.integers(0, len(text)))
        if data.draw(st.booleans()):
            i = len(text) - i
        if op == "delete":
            text = text[:i] + text[i + 1 :]
        elif op == "insert":
            text = text[:i] + data.draw(chars) + text[i:]
        elif op == "replace":
            text = text[:i] + data.draw(chars) + text[i + 1 :]
        else:
            text = text[:i]
    return text


def check_outcome(data: bytes) -> None:
    """Either a consistent world or an LtsFormatError naming a line of the text."""
    n_lines = data.count(b"\n") + 1
    try:
        C = lts.read_aut(io.BytesIO(data), compiled=True)
    except LtsFormatError as err:
        assert isinstance(err.line, int) and 1 <= err.line <= n_lines, (str(err), n_lines)
        return
    head = HEADER.match(data.split(b"\n", 1)[0].decode("utf-8").lstrip("\ufeff"))
    assert head is not None
    initial, n_transitions, n_states = map(int, head.groups())
    assert C.n_states == n_states and C.graph["initial"] == initial
    assert C.n_transitions + C.duplicates == n_transitions
    G = lts.read_aut(io.BytesIO(data))
    assert G.number_of_edges() == C.n_transitions and G.number_of_nodes() == n_states


def check_agreement(data: bytes) -> None:
    """The fast path accepts only what the reference accepts, and reads it alike."""
    try:
        header = _autgrammar.parse_header(data)
    except LtsFormatError:
        return
    fast = _autgrammar.parse_vectorised(data, header)
    try:
        slow = _autgrammar.parse_reference(data, header)
    except LtsFormatError:
        assert fast is None
        return
    if fast is not None:
        assert_same_parse(fast, slow)


class TestProperties:
    @given(aut_texts())
    def test_valid_texts_read_as_written_and_by_the_fast_path(self, case):
        text, n_states, initial, expected = case
        G = read_text(text)
        assert edges(G) == expected
        assert set(G.nodes) == set(range(n_states)) and G.graph["initial"] == initial
        fast, slow = parse_both(text.encode())
        assert fast is not None, "a tool-like text fell off the fast path"
        assert_same_parse(fast, slow)

    @given(aut_texts(min_rows=2), st.data())
    def test_mutated_texts_parse_consistently_or_name_a_line(self, case, data):
        mutated = mutate(case[0], data).encode("utf-8", "surrogatepass")
        check_outcome(mutated)
        check_agreement(mutated)

    @given(aut_texts(min_rows=2), st.data())
    def test_mutated_bytes_parse_consistently_or_name_a_line(self, case, data):
        raw = bytearray(case[0].encode())
        for _ in range(data.draw(st.integers(1, 3))):
            i = data.draw(st.integers(0, len(raw)))
            raw[i:i] = bytes([data.draw(st.integers(0, 255))])
        check_outcome(bytes(raw))
        check_agreement(bytes(raw))

    @given(aut_texts(min_rows=2), st.integers(0, 200))
    def test_truncated_texts_parse_consistently_or_name_a_line(self, case, cut):
        truncated = case[0].encode()[:cut]
        check_outcome(truncated)
        check_agreement(truncated)


class TestChunks:
    def test_labels_are_numbered_alike_across_chunks(self, monkeypatch):
        rows = [(k % 7, ("a", "b c", "d" * 40, "é")[k % 4], (k * 3) % 7) for k in range(300)]
        text = f"des (0,{len(rows)},7)\n" + "".join(f'({s},"{a}",{t})\n' for s, a, t in rows)
        whole = read_text(text, compiled=True)
        monkeypatch.setattr(_autgrammar, "CHUNK", 64)
        data = text.encode()
        fast, slow = parse_both(data)
        assert fast is not None
        assert_same_parse(fast, slow)
        chunked = read_text(text, compiled=True)
        assert chunked.actions == whole.actions == ["a", "b c", "d" * 40, "é"]
        assert np.array_equal(chunked.act, whole.act)
        # The streaming readers too, in reads of 100 bytes: both parsers.
        monkeypatch.setattr(_autstream, "READ_SIZE", 100)
        for native in (False, True) if _autstream.NATIVE else (False,):
            _, streamed, _ = _autstream.stream(io.BytesIO(data), native=native)
            assert_same_parse(streamed, slow)

    def test_both_ways_of_sorting_give_the_same_compiled_form(self, monkeypatch):
        text = "des (3,7,5)\n(4,b,0)\n(0,a,1)\n(4,b,0)\n(2,c,2)\n(0,a,0)\n(0,b,1)\n(0,a,1)\n"
        one_key = read_text(text, compiled=True)
        monkeypatch.setattr(aut, "_KEY_LIMIT", 0)  # as if the key could overflow
        three_keys = read_text(text, compiled=True)
        for name in ("src", "act", "dst"):
            assert np.array_equal(getattr(one_key, name), getattr(three_keys, name))
        assert one_key.duplicates == three_keys.duplicates == 2
        assert one_key.src.tolist() == [0, 0, 0, 2, 4]

    def test_a_hash_collision_falls_back_to_exact_numbering(self, monkeypatch):
        monkeypatch.setattr(_autgrammar, "MIX", np.zeros(4, dtype=np.uint64))  # all collide
        data = b'des (0,3,2)\n(0,"ab",1)\n(1,"ba",0)\n(1,"ab",1)\n'
        G = lts.read_aut(io.BytesIO(data))
        assert edges(G) == {(0, "ab", 1), (1, "ba", 0), (1, "ab", 1)}
        fast, slow = parse_both(data)  # the vectorised recogniser, which hashes labels
        assert fast is not None
        assert_same_parse(fast, slow)
        _, twin, _ = _autstream.stream(io.BytesIO(data), native=False)
        assert_same_parse(twin, slow)


# --------------------------------------------------------------------------
# writing


class TestWriteAut:
    def test_the_initial_state_is_numbered_zero_and_labels_quoted_when_needed(self):
        G = lts.from_transitions([("b", "go", "a"), ("a", "i", "b"), ("a", "say, hi", "a")])
        G.graph["initial"] = "a"
        out = io.StringIO()
        numbering = lts.write_aut(G, out)
        assert numbering == {"a": 0, "b": 1}
        assert out.getvalue() == 'des (0,3,2)\n(0,i,1)\n(0,"say, hi",0)\n(1,go,0)\n'

    def test_an_initial_argument_overrides_the_graph(self):
        G = examples.door()
        out = io.StringIO()
        assert lts.write_aut(G, out, initial="broken")["broken"] == 0
        assert read_text(out.getvalue()).graph["initial"] == 0

    def test_output_is_deterministic(self):
        G = examples.door()
        first, second = io.StringIO(), io.StringIO()
        lts.write_aut(G, first)
        lts.write_aut(G.copy(), second)
        assert first.getvalue() == second.getvalue()

    def test_targets_path_text_and_binary_files(self, tmp_path):
        G = examples.door()
        path = tmp_path / "door.aut"
        lts.write_aut(G, path)
        binary = io.BytesIO()
        lts.write_aut(G, binary)
        assert path.read_bytes() == binary.getvalue()
        assert binary.getvalue().startswith(b"des (0,3,3)\n")

    def test_a_compiled_world_writes_like_its_graph(self):
        G = examples.door()
        a, b = io.StringIO(), io.StringIO()
        lts.write_aut(G, a)
        lts.write_aut(lts.compile(G), b)
        assert a.getvalue() == b.getvalue()

    def test_non_string_labels_are_written_with_str(self):
        G = lts.from_transitions([(0, (100, 100), 1), (1, 3, 0)])
        out = io.StringIO()
        lts.write_aut(G, out, initial=0)
        assert edges(read_text(out.getvalue())) == {(0, "(100, 100)", 1), (1, "3", 0)}

    def test_errors(self):
        G = lts.from_transitions([(0, "a", 1)])
        with pytest.raises(LtsError, match="no initial state"):
            lts.write_aut(G, io.StringIO())
        with pytest.raises(LtsError, match="not a state"):
            lts.write_aut(G, io.StringIO(), initial=5)
        with pytest.raises(LtsError, match="not a state"):
            lts.write_aut(G, io.StringIO(), initial=[0])
        with pytest.raises(LtsError, match="line break"):
            lts.write_aut(lts.from_transitions([(0, "a\nb", 0)]), io.StringIO(), initial=0)
        with pytest.raises(LtsError, match="both be written"):
            lts.write_aut(lts.from_transitions([(0, 1, 0), (0, "1", 0)]), io.StringIO(), initial=0)
        with pytest.raises(LtsError, match="MultiDiGraph"):
            lts.write_aut(nx.DiGraph(), io.StringIO(), initial=0)

    @given(
        strategies.worlds(
            states=st.one_of(st.integers(-3, 3), st.text(max_size=2)),
            actions=st.text(LABEL_CHARS, max_size=5),
            min_transitions=1,
        ),
        st.data(),
    )
    def test_writing_then_reading_gives_an_isomorphic_world(self, G, data):
        initial = data.draw(st.sampled_from(list(G.nodes)))
        out = io.StringIO()
        numbering = lts.write_aut(G, out, initial=initial)
        H = read_text(out.getvalue())
        assert numbering[initial] == 0 == H.graph["initial"]
        assert sorted(numbering.values()) == list(range(G.number_of_nodes()))
        assert edges(H) == {(numbering[s], a, numbering[t]) for s, a, t in edges(G)}
        assert set(H.nodes) == set(numbering.values())

    @settings(max_examples=50)
    @given(aut_texts())
    def test_reading_then_writing_then_reading_is_stable(self, case):
        G = read_text(case[0])
        out = io.StringIO()
        lts.write_aut(G, out)
        H = read_text(out.getvalue())
        numbering = lts.write_aut(G, io.StringIO())
        assert edges(H) == {(numbering[s], a, numbering[t]) for s, a, t in edges(G)}
