"""Reading and writing the Aldebaran ``.aut`` format (SPEC §4, §7 and §13).

``.aut`` is the plain-text LTS format of CADP, mCRL2 and LTSmin, and of the
VLTS benchmark suite. A file is a header and one transition per line::

    des (0, 3, 2)
    (0, "send(d1, true)", 1)
    (1, i, 0)
    (1, "tau", 1)

The header gives the initial state, the number of transition lines and the
number of states; states are numbered ``0..n_states-1``.

The grammar this module accepts, and writes (the choices the format leaves
open are written down in ``docs/interchange.md``):

- blanks (spaces, tabs) anywhere between tokens; lines end in LF or CR LF;
  the last line needs no line break; trailing blank lines are ignored, a
  blank line anywhere else is an error;
- a label is quoted, ``"..."``, and then holds anything but a line break
  (commas, parentheses, blanks, and ``"`` too: as in CADP, the closing quote
  is the last ``"`` before the final ``, target)``); or it is bare, and then
  holds no ``"`` and no ``,``, and its surrounding blanks are not part of it;
  ``"a"`` and ``a`` are the same label;
- every state number, the initial state's included, lies in
  ``0..n_states-1``, and the header's transition count equals the number of
  transition lines; a transition repeated on several lines is kept once and
  the repeats are counted (``duplicates``);
- a header may declare states that no transition touches (isolated states),
  but at most ``max_isolated`` of them (default :data:`DEFAULT_MAX_ISOLATED`):
  reading costs memory in proportion to the transitions, not to the declared
  count, so a 22-byte ``des (0, 0, 2147483647)`` is an error, not 2³¹ states;
- the header line is at most :data:`HEADER_LIMIT` bytes and a transition
  line at most :data:`LINE_LIMIT`, so an endless input such as
  ``/dev/zero`` is refused after one read.

Reading streams the input in chunks of a few megabytes (``lts._autstream``):
memory is the transition arrays plus a constant, never the file. The lines
are parsed in C (``lts/_autparse.c``) or, without a compiler, by a
pure-Python twin that reads alike; any line either does not accept goes to
the reference checks, which say what was expected at that line.

Names survive the round trip through a **sidecar**: :func:`write_aut` to a
path writes ``PATH.names.json`` beside the file when the ``.aut`` text alone
would lose something (the states' labels, labels that are not strings,
probabilities, several initial states, graph attributes), and
:func:`read_aut` of a path reads it back when it is there and belongs to that
file (see ``docs/interchange.md``).
"""

from __future__ import annotations

import gc
import json
import os
import re
from collections.abc import Hashable, Iterable
from typing import IO, Any, Literal, NamedTuple, overload

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts._autgrammar import HEADER_LIMIT, LINE_LIMIT, MAX_STATES, Header, Parsed
from lts._autstream import Digest, stream
from lts._codec import decode, decode_all, encode, encode_all
from lts._flat import TextOut, flatten, initial_indices, is_range, label_texts, numbering
from lts._validate import require_count, require_path
from lts.compiled import CompiledLTS, IntegerStates
from lts.errors import LtsError, LtsFormatError, LtsTypeError

try:  # in-place sorting of files in source order (setup.py); numpy sorts otherwise
    from lts._autparse import count_touched, sort_by_source
except ImportError:  # pragma: no cover - an install without a C compiler
    count_touched = sort_by_source = None  # type: ignore[assignment]

__all__ = [
    "DEFAULT_MAX_ISOLATED",
    "HEADER_LIMIT",
    "LINE_LIMIT",
    "MAX_STATES",
    "NAMES_SUFFIX",
    "read_aut",
    "write_aut",
]

#: The default of ``read_aut(max_isolated=...)``: how many declared states no
#: transition may touch. Each costs a node (about 400 bytes in a networkx
#: graph), so 2^16 of them stay within some 30 MB.
DEFAULT_MAX_ISOLATED = 1 << 16
#: What :func:`write_aut` appends to a path for its names sidecar
#: (``world.aut`` -> ``world.aut.names.json``).
NAMES_SUFFIX = ".names.json"
#: The sidecar's ``format`` and ``version`` fields.
_NAMES_FORMAT = "reversibility-models/aut-names"
_NAMES_VERSION = 1
#: Graph attributes a file read without a sidecar has (``read_aut`` sets them).
_PLAIN_GRAPH = frozenset({"initial", "internal", "duplicates"})
#: Rows formatted per write, so that writing never holds the whole text.
_WRITE_ROWS = 1 << 16
#: Below this, ``(source * n_labels + label) * n_states + target`` fits an int64.
_KEY_LIMIT = 2**62

# Labels written without quotes: identifiers, as VLTS writes "i" and "MIRQ2".
_BARE_LABEL = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

Source = str | os.PathLike[str] | IO[str] | IO[bytes]


class _Names(NamedTuple):
    """What a sidecar gives back: labels by file number, by label text, graph, prob."""

    states: list[Hashable] | None  # None: the file's numbers are the labels
    actions: dict[str, Hashable]
    graph: dict[Any, Any]
    prob: npt.NDArray[np.float64] | None  # by transition line


# --------------------------------------------------------------------------
# building the world


def _cut(arr: npt.NDArray[np.int32], k: int) -> npt.NDArray[np.int32]:
    """The first ``k`` entries, in place where ``arr`` owns its memory."""
    if arr.flags.owndata and arr.flags.c_contiguous:
        arr.resize(k, refcheck=False)
        return arr
    return arr[:k].copy()


def _sorted_unique(
    arrays: list[npt.NDArray[np.int32]], n: int, k: int, prob: npt.NDArray[np.float64] | None
) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32], npt.NDArray[np.int32], Any, int]:
    """``(src, act, dst, prob, duplicates)``: sorted by ``(src, act, dst)``, repeats dropped.

    ``arrays`` (``[src, act, dst]``) is emptied as its arrays are used, so
    that each is freed as soon as it is not needed.
    """
    m = len(arrays[0])
    if prob is None and sort_by_source is not None:
        kept = sort_by_source(*arrays)  # files in source order: in place, one run at a time
        if kept >= 0:
            src, act, dst = (_cut(a, kept) for a in arrays)
            arrays.clear()
            return src, act, dst, None, m - kept
    if n * n * k < _KEY_LIMIT:
        # One int64 key per transition, built in place: a stable sort of
        # input sorted by source (as tools write it) is nearly linear, and the
        # sorted keys give back the triples by division, without gathers.
        key = arrays.pop(0).astype(np.int64)
        key *= k
        key += arrays.pop(0)
        key *= n
        key += arrays.pop(0)
        if prob is None:
            key.sort(kind="stable")
        else:
            order = np.argsort(key, kind="stable")
            key, prob = key[order], prob[order]
        unique = np.ones(len(key), dtype=bool)
        unique[1:] = key[1:] != key[:-1]
        kept_keys = key[unique]
        del key
        if prob is not None:
            prob = prob[unique]
        dst = (kept_keys % n).astype(np.int32)
        kept_keys //= n
        act = (kept_keys % k).astype(np.int32)
        src = (kept_keys // k).astype(np.int32)
    else:
        s, a, t = arrays
        arrays.clear()
        order = np.lexsort((t, a, s))
        s, a, t = s[order], a[order], t[order]
        unique = np.ones(len(order), dtype=bool)
        unique[1:] = (s[1:] != s[:-1]) | (a[1:] != a[:-1]) | (t[1:] != t[:-1])
        src, act, dst = s[unique], a[unique], t[unique]
        if prob is not None:
            prob = prob[order][unique]
    return src, act, dst, prob, m - len(src)


def _compiled(
    arrays: list[npt.NDArray[np.int32]],
    texts: list[str],
    header: Header,
    tau: frozenset[str],
    names: _Names | None = None,
) -> CompiledLTS:
    """The world of the parsed ``arrays`` (``[src, act, dst]``, emptied as they are used)."""
    n, k = header.n_states, max(len(texts), 1)
    src, act, dst, prob, duplicates = _sorted_unique(
        arrays, n, k, None if names is None else names.prob
    )
    if names is None:
        internal = frozenset(label for label in texts if label in tau)
        graph: dict[Any, Any] = {
            "initial": header.initial,
            "internal": internal,
            "duplicates": duplicates,
        }
        states: Any = range(n)
        actions: list[Hashable] = list(texts)
    else:
        graph = dict(names.graph)
        states = range(n) if names.states is None else names.states
        actions = [names.actions[text] for text in texts]
    C = CompiledLTS(
        states, actions, src, act, dst, graph=graph, duplicates=duplicates, presorted=True
    )
    if prob is not None:
        C.prob = prob
    return C


def _graph(C: CompiledLTS) -> nx.MultiDiGraph:
    G = nx.MultiDiGraph()
    G.graph.update(C.graph)
    st: Any
    if isinstance(C.states, IntegerStates) and is_range(C.states):
        st = range(C.n_states)
    else:
        st = list(C.states)
    G.add_nodes_from(st)
    names, add = C.actions, G.add_edge
    triples = zip(C.src.tolist(), C.act.tolist(), C.dst.tolist(), strict=True)
    # A million edges make millions of dicts, each tracked by the cyclic
    # garbage collector, whose passes over them would double the time; none
    # of them can be freed while the graph is being built.
    collecting = gc.isenabled()
    gc.disable()
    try:
        if C.prob is None:
            for s, a, t in triples:
                add(st[s], st[t], key=names[a])
        else:
            for (s, a, t), p in zip(triples, C.prob.tolist(), strict=True):
                add(st[s], st[t], key=names[a], prob=p)
    finally:
        if collecting:
            gc.enable()
    return G


def _check_tau(tau: Any) -> frozenset[str]:
    if isinstance(tau, str | bytes):
        raise LtsTypeError(
            f"tau must be a collection of labels such as ('i', 'tau'), got the string {tau!r}"
        )
    try:
        labels = frozenset(tau)
    except TypeError as err:
        raise LtsTypeError(f"tau must be a collection of labels, got {tau!r}") from err
    for label in labels:
        if not isinstance(label, str):
            raise LtsTypeError(f"tau must hold label strings, got {label!r}")
    return labels


def _check_isolated(parsed: Parsed, header: Header, max_isolated: int) -> None:
    """Refuse, before building anything per state, too many states no transition touches."""
    n, m = header.n_states, len(parsed.src)
    if n - 1 <= max_isolated:
        return  # even no transition at all would leave few enough
    if n - (2 * m + 1) > max_isolated:
        # Far more states than transitions: sorting the few is cheap.
        touched = np.union1d(parsed.src, parsed.dst)
        count = len(touched) + int(not np.isin(header.initial, touched))
    elif count_touched is not None:
        # n is O(m + max_isolated) here, so a mask of the states is too (and
        # costs less than sorting).
        count = count_touched(n, header.initial, parsed.src, parsed.dst)
    else:  # pragma: no cover - an install without a C compiler
        mask = np.zeros(n, dtype=bool)
        for arr in (parsed.src, parsed.dst):
            for lo in range(0, m, 1 << 22):  # fancy indexing converts its index to intp
                mask[arr[lo : lo + (1 << 22)]] = True
        mask[header.initial] = True
        count = int(np.count_nonzero(mask))
    isolated = n - count
    if isolated > max_isolated:
        raise LtsFormatError(
            f"the header declares {header.n_states} states but the transitions touch only "
            f"{count} (the initial state included): {isolated} isolated states, more than "
            f"max_isolated={max_isolated}; reading them would cost memory for each, so pass "
            "a larger max_isolated= if the file really means them",
            line=1,
        )


# --------------------------------------------------------------------------
# the names sidecar


def _names_path(source: Any, names: Any) -> str | os.PathLike[str] | None:
    """Which sidecar to read: the option's, or the one beside a path; ``None`` for none."""
    if names is False:
        return None
    if names is None or names is True:
        if not isinstance(source, str | os.PathLike):
            if names is True:
                raise LtsError(
                    "names=True looks for the sidecar beside the file, but the source is a "
                    "file object: pass names=PATH"
                )
            return None
        beside = os.fspath(source) + NAMES_SUFFIX
        if names is True or os.path.exists(beside):
            return beside
        return None
    if isinstance(names, bool | int):
        raise LtsTypeError(f"names must be None, True, False or a path, got {names!r}")
    return require_path(names, "the names sidecar path")


def _sidecar_error(path: Any, message: str) -> LtsFormatError:
    return LtsFormatError(f"the names sidecar {os.fspath(path)!r} {message}")


def _read_names(path: Any, digest: Digest, header: Header, labels: list[str]) -> _Names:
    """The sidecar at ``path``, checked against the file it was written for."""
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise _sidecar_error(path, "does not exist (names=False reads without it)") from None
    try:
        doc = json.loads(raw)
    except (ValueError, RecursionError) as err:
        raise _sidecar_error(path, f"is not JSON ({err})") from err
    if not isinstance(doc, dict) or doc.get("format") != _NAMES_FORMAT:
        raise _sidecar_error(path, f"is not a names sidecar (no format {_NAMES_FORMAT!r})")
    if doc.get("version") != _NAMES_VERSION:
        raise _sidecar_error(
            path, f"has version {doc.get('version')!r}; this reader knows {_NAMES_VERSION}"
        )
    aut = doc.get("aut")
    if (
        not isinstance(aut, dict)
        or aut.get("size") != digest.size
        or aut.get("crc32") != (digest.crc32)
    ):
        raise _sidecar_error(
            path,
            "was written for another file (its size and CRC-32 are not this file's): the .aut "
            "file changed since; pass names=False to read it without the names",
        )
    pairs = doc.get("actions")
    if not isinstance(pairs, list) or not all(
        isinstance(p, list) and len(p) == 2 and isinstance(p[0], str) for p in pairs
    ):
        raise _sidecar_error(path, "has no list of [text, label] pairs under 'actions'")
    try:
        states = None if doc.get("states") is None else decode_all(doc["states"], "state")
        actions = {text: decode(label, "action") for text, label in pairs}
        graph = decode(doc.get("graph"), "graph attribute", attribute=True)
    except LtsFormatError as err:
        raise _sidecar_error(path, f"holds a bad label: {err}") from err
    if not isinstance(graph, dict):
        raise _sidecar_error(path, "has no dictionary under 'graph'")
    if states is not None:
        if len(states) != header.n_states:
            raise _sidecar_error(
                path, f"names {len(states)} states; the file declares {header.n_states}"
            )
        if len(set(states)) != len(states):
            raise _sidecar_error(path, "names two states alike")
    if len(actions) != len(pairs) or len(set(actions.values())) != len(actions):
        raise _sidecar_error(path, "names two actions alike")
    missing = [text for text in labels if text not in actions]
    if missing:
        raise _sidecar_error(path, f"does not name the label {missing[0]!r} of the file")
    prob = doc.get("prob")
    if prob is not None:
        ok = isinstance(prob, list) and len(prob) == header.n_transitions
        ok = ok and all(p is None or type(p) in (int, float) for p in prob)
        if not ok:
            raise _sidecar_error(path, "has no probability (or null) per transition line")
        prob = np.array([np.nan if p is None else p for p in prob], dtype=np.float64)
    return _Names(states, actions, graph, prob)


# --------------------------------------------------------------------------
# reading


@overload
def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ...,
    compiled: Literal[False] = ...,
    max_isolated: int = ...,
    names: bool | str | os.PathLike[str] | None = ...,
) -> nx.MultiDiGraph: ...
@overload
def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ...,
    compiled: Literal[True],
    max_isolated: int = ...,
    names: bool | str | os.PathLike[str] | None = ...,
) -> CompiledLTS: ...
@overload
def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ...,
    compiled: bool = ...,
    max_isolated: int = ...,
    names: bool | str | os.PathLike[str] | None = ...,
) -> nx.MultiDiGraph | CompiledLTS: ...


def read_aut(
    source: Source,
    *,
    tau: Iterable[str] = ("i", "tau"),
    compiled: bool = False,
    max_isolated: int = DEFAULT_MAX_ISOLATED,
    names: bool | str | os.PathLike[str] | None = None,
) -> nx.MultiDiGraph | CompiledLTS:
    """Read a world from an Aldebaran ``.aut`` file.

    Parameters
    ----------
    source : str, os.PathLike or file object
        A path, or a file object open for reading (text or binary; a pipe
        or FIFO will do: the input is read once, in chunks).
    tau : collection of str, default ``("i", "tau")``
        Labels that are internal actions (CADP writes ``i``, mCRL2 ``tau``).
        They are recorded in ``graph["internal"]``, never renamed.
    compiled : bool, default False
        Return a :class:`~lts.CompiledLTS` without building a networkx graph:
        the fast path for large files.
    max_isolated : int, default :data:`DEFAULT_MAX_ISOLATED`
        How many of the declared states may be touched by no transition
        (the initial state counts as touched). Reading costs memory per
        state, so this bound keeps the cost in proportion to the file's
        transitions: ``des (0, 0, 2147483647)`` is refused at once instead
        of building 2³¹ states.
    names : None, bool or path, default None
        The names sidecar :func:`write_aut` writes (``PATH`` +
        :data:`NAMES_SUFFIX`), which gives back the states' and actions'
        labels, the graph attributes and ``prob``. ``None``: read it if it
        is beside a path ``source``; ``True``: it must be there; a path:
        read that one (also for a file object); ``False``: ignore it.

    Returns
    -------
    networkx.MultiDiGraph or CompiledLTS
        Without a sidecar the states are the integers ``0..n_states-1`` of
        the file, the edge keys the labels (strings), and ``graph`` holds
        ``"initial"`` (the initial state), ``"internal"`` (a frozenset of the
        labels of ``tau`` that occur) and ``"duplicates"`` (how many
        transition lines repeated an earlier one and were kept once). With
        one, the states, labels, graph attributes and ``prob`` written.

    Raises
    ------
    LtsFormatError
        On any malformed input, with ``line`` set to the 1-based line number
        and a message saying what was expected there; also for more than
        ``max_isolated`` isolated states, a header line longer than
        :data:`HEADER_LIMIT` bytes (such as ``/dev/zero``'s) or a transition
        line longer than :data:`LINE_LIMIT`; and for a sidecar that is
        malformed, missing (when asked for) or belongs to another file (its
        size and CRC-32 differ).
    LtsTypeError
        If ``source``, ``tau``, ``compiled``, ``max_isolated`` or ``names``
        is not of an accepted type (``None`` for the source, a string for
        ``tau``).
    LtsError
        If the path is empty, ``max_isolated`` negative, or ``names=True``
        with a file object.
    OSError
        If the file cannot be opened.

    See Also
    --------
    write_aut : The writer, and its sidecar.
    lts.load : A saved world, memory-mapped: no parsing at all.

    Notes
    -----
    ``O(m)`` for ``m`` transition lines, read in chunks of 4 MB and parsed
    in C (or by the pure-Python twin); memory ``O(m + max_isolated)``: the
    transition arrays (12 bytes per line) and one chunk, never the file.
    The arrays grow in place, and a file in source order (as tools write
    them) is sorted in place, one state's transitions at a time. An input
    is refused within the chunk that holds its first bad line. The
    format's choices are in the module docstring and in
    ``docs/interchange.md``.

    References
    ----------
    The Aldebaran format of CADP, as written by mCRL2's ``ltsconvert`` and
    used by the VLTS benchmark suite.

    Examples
    --------
    >>> import io
    >>> text = 'des (0, 3, 2)\\n(0, "send(d1, true)", 1)\\n(1, i, 0)\\n(1, i, 0)\\n'
    >>> G = read_aut(io.StringIO(text))
    >>> sorted(G.edges(keys=True))
    [(0, 1, 'send(d1, true)'), (1, 0, 'i')]
    >>> G.graph["initial"], sorted(G.graph["internal"]), G.graph["duplicates"]
    (0, ['i'], 1)
    >>> read_aut(io.StringIO("des (0, 1, 2)\\n(0, a, 2)\\n"), compiled=True)
    Traceback (most recent call last):
    ...
    lts.errors.LtsFormatError: line 2: the target state 2 is out of range: ...
    """
    labels = _check_tau(tau)
    if not isinstance(compiled, bool):
        raise LtsTypeError(f"compiled must be True or False, got {compiled!r}")
    isolated = require_count(max_isolated, "max_isolated")
    if not (names is None or isinstance(names, bool | str | os.PathLike)):
        raise LtsTypeError(f"names must be None, True, False or a path, got {names!r}")
    sidecar = _names_path(source, names)
    header, parsed, digest = stream(source, checksum=sidecar is not None)
    extra = None if sidecar is None else _read_names(sidecar, digest, header, parsed.labels)
    _check_isolated(parsed, header, isolated)
    # Taken apart, so that each array is freed as soon as it is used.
    arrays, texts = [parsed.src, parsed.act, parsed.dst], parsed.labels
    del parsed
    C = _compiled(arrays, texts, header, labels, extra)
    return C if compiled else _graph(C)


# --------------------------------------------------------------------------
# writing


def _quote(label: str) -> str:
    if "\n" in label or "\r" in label:
        raise LtsError(f"the label {label!r} holds a line break, which .aut cannot represent")
    return label if _BARE_LABEL.fullmatch(label) else f'"{label}"'


def _write_json(path: Any, doc: Any) -> None:
    tmp = os.fspath(path) + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(doc, f, allow_nan=False, separators=(",", ":"))
    os.replace(tmp, path)


def write_aut(
    G: nx.MultiDiGraph | CompiledLTS,
    target: Any,
    *,
    initial: Hashable | None = None,
    names: bool | str | os.PathLike[str] | None = None,
) -> dict[Hashable, int]:
    """Write a world as an Aldebaran ``.aut`` file (and its names, beside it).

    Parameters
    ----------
    G : networkx.MultiDiGraph or CompiledLTS
        The world: any world :func:`lts.explore` returns included.
    target : str, os.PathLike or file object
        A path, or a file object open for writing (text or binary).
    initial : state, set or frozenset, optional
        The initial state, or a set of initial states; by default ``G.graph["initial"]``,
        which may also be a collection of states (as :func:`lts.explore`
        records them).
    names : None, bool or path, default None
        The names sidecar (see Notes). ``None``: beside a path ``target``
        (``target`` + :data:`NAMES_SUFFIX`), written when the file alone
        would lose something and removed (if an earlier write left one)
        when not; ``True``: always written there; a path: written there
        (also for a file object); ``False``: none written.

    Returns
    -------
    dict
        The state numbering used: state -> number in the file.

    Raises
    ------
    LtsTypeError
        If ``G`` is not a world, ``target`` neither a path nor a file
        object with a ``write`` method (``None``), ``initial`` unhashable,
        ``names`` of another type, or a label is one the sidecar cannot
        write faithfully (a ``numpy.int64``, an object).
    LtsError
        If there is no initial state, it is not a state of ``G``, a label
        holds a line break, two labels print alike, or ``names=True`` with
        a file object.
    OSError
        If the file cannot be opened for writing.

    See Also
    --------
    read_aut : The reader, which finds the sidecar.
    lts.save : A saved world: arrays that memory-map, names included.

    Notes
    -----
    The initial state is numbered 0 and the others follow in the graph's node
    order; with several initial states, they are numbered ``0..k-1`` (in
    node order), the header names 0 and the sidecar the whole set. When the
    states already are the integers ``0..n-1`` with initial state 0 (or
    initial states ``0..k-1``) they keep their numbers. Transitions are
    written sorted by source number, label and target number, so the output
    depends only on the world and the numbering. Labels are written with
    ``str``, bare when they are identifiers (``i``, ``tau``, ``MIRQ2``),
    otherwise quoted, without escaping (see :func:`read_aut` for how a ``"``
    inside is read).

    The sidecar is needed when the states are not the file's numbers, some
    action label is not a string, the world has ``prob``, several initial
    states, or graph attributes other than ``initial``, ``internal`` and
    ``duplicates``. It is JSON: the labels by file number, the actions by
    their text, the graph attributes, ``prob`` by line, and the size and
    CRC-32 of the ``.aut`` text it belongs to (``docs/interchange.md``).
    Files are written to a temporary name and renamed, so a reader never
    sees half a file. ``O(m log m)``.

    Examples
    --------
    >>> import io
    >>> import lts
    >>> G = lts.from_transitions([("off", "press", "on"), ("on", "press", "off"),
    ...                           ("on", "unplug(now)", "dead")])
    >>> out = io.StringIO()
    >>> write_aut(G, out, initial="off")
    {'off': 0, 'on': 1, 'dead': 2}
    >>> print(out.getvalue(), end="")
    des (0,3,3)
    (0,press,1)
    (1,press,0)
    (1,"unplug(now)",2)
    """
    to_path = isinstance(target, str | os.PathLike)
    if to_path:
        require_path(target, "the .aut path")
    elif not callable(getattr(target, "write", None)):
        raise LtsTypeError(
            f"expected a path or a file object to write .aut to, got {type(target).__name__}"
        )
    if not (names is None or isinstance(names, bool | str | os.PathLike)):
        raise LtsTypeError(f"names must be None, True, False or a path, got {names!r}")
    if names is True and not to_path:
        raise LtsError("names=True writes the sidecar beside a path target: pass names=PATH")
    if isinstance(names, str | os.PathLike):
        require_path(names, "the names sidecar path")
    flat = flatten(G)
    n = flat.n_states
    inits = initial_indices(flat, initial)
    texts = label_texts(flat.actions)
    written = [_quote(text) for text in texts]
    identity = is_range(flat.states) and inits == list(range(len(inits)))
    number = np.arange(n, dtype=np.int64)
    if not identity:
        rest = np.ones(n, dtype=bool)
        rest[inits] = False
        order = np.concatenate([np.asarray(inits, dtype=np.int64), np.flatnonzero(rest)])
        number[order] = np.arange(n, dtype=np.int64)
    rank = np.empty(len(texts), dtype=np.int64)
    rank[sorted(range(len(texts)), key=texts.__getitem__)] = np.arange(len(texts))
    s_num, t_num = number[flat.src], number[flat.dst]
    rows = np.lexsort((t_num, rank[flat.act], s_num))
    s_num, a_col, t_num = s_num[rows], flat.act[rows], t_num[rows]

    graph = dict(flat.graph)
    if initial is not None:
        graph["initial"] = initial
    plain = (
        identity
        and all(type(a) is str for a in flat.actions)
        and flat.prob is None
        and len(inits) == 1
        and set(graph) <= _PLAIN_GRAPH
        and type(graph.get("initial")) is int
    )
    sidecar: Any = None
    if names is True or isinstance(names, str | os.PathLike):
        sidecar = os.fspath(target) + NAMES_SUFFIX if names is True else names
    elif names is None and to_path:
        sidecar = None if plain else os.fspath(target) + NAMES_SUFFIX
    doc = None
    if sidecar is not None:  # encode first: a label it cannot write fails before any file
        by_number = np.empty(n, dtype=np.int64)
        by_number[number] = np.arange(n, dtype=np.int64)
        states = None
        if not identity:
            labels = list(flat.states)
            states = encode_all([labels[i] for i in by_number.tolist()], "state")
        doc = {
            "format": _NAMES_FORMAT,
            "version": _NAMES_VERSION,
            "states": states,
            "actions": [
                [text, encode(a, "action")] for text, a in zip(texts, flat.actions, strict=True)
            ],
            "graph": encode(graph, "graph attribute", attribute=True),
            "prob": None,
        }
        if flat.prob is not None:
            p = flat.prob[rows]
            doc["prob"] = [None if x != x else x for x in p.tolist()]

    out = TextOut(target)
    ok = False
    try:
        out.write(f"des (0,{len(rows)},{n})\n")
        for lo in range(0, len(rows), _WRITE_ROWS):
            chunk = zip(
                s_num[lo : lo + _WRITE_ROWS].tolist(),
                a_col[lo : lo + _WRITE_ROWS].tolist(),
                t_num[lo : lo + _WRITE_ROWS].tolist(),
                strict=True,
            )
            out.write("".join([f"({s},{written[a]},{t})\n" for s, a, t in chunk]))
        ok = True
    finally:
        out.close(ok)
    if doc is not None:
        doc["aut"] = {"size": out.size, "crc32": out.crc}
        _write_json(sidecar, doc)
    elif names is None and to_path:
        stale = os.fspath(target) + NAMES_SUFFIX
        if os.path.exists(stale):
            os.remove(stale)  # it described an earlier file of this name
    return numbering(flat.states, number)
