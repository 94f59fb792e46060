"""Saved worlds: a compiled world on disk, loaded again without parsing (issue 24, SPEC §12).

:func:`save` writes a :class:`~lts.CompiledLTS` as a folder: one ``.npy``
file per array (the transitions, ``prob``, integer state labels) and
``world.json`` with the counts, the labels, the graph attributes and, per
array, its dtype, shape, size in bytes and CRC-32. :func:`load` reads it
back; with ``mmap=True`` the arrays are memory-mapped and read only when a
question touches them, so loading costs the labels and little else.
``docs/interchange.md`` documents the format field by field.

Nothing written is trusted on reading: the metadata's fields and types, each
file's ``.npy`` header (dtype, shape) and size are checked at once; each
array's CRC-32, its indices' ranges and the transitions' order when it is
read (at once without ``mmap``, on first use with it). A truncated, altered
or incomplete folder is an :class:`~lts.LtsFormatError`, never a crash or a
different world.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
import zlib
from collections.abc import Hashable, Sequence
from typing import Any, NamedTuple

import networkx as nx
import numpy as np
import numpy.typing as npt

from lts._codec import decode, decode_all, encode, encode_all
from lts._validate import require_path
from lts.compiled import CompiledLTS, IntegerStates, compile
from lts.core import check_world
from lts.errors import LtsError, LtsFormatError, LtsTypeError

__all__ = ["FORMAT", "FORMAT_VERSION", "load", "save"]

#: The ``format`` field of ``world.json``.
FORMAT = "reversibility-models/world"
#: The ``version`` field of ``world.json`` this module writes and reads.
FORMAT_VERSION = 1
_META = "world.json"
_STATES_JSON = "states.json"
#: The arrays a saved world may hold: dtype (as ``.npy`` writes it), and
#: whether its length is the number of transitions (else of states).
_ARRAYS = {
    "src": ("<i4", True),
    "act": ("<i4", True),
    "dst": ("<i4", True),
    "prob": ("<f8", True),
    "states": ("<i8", False),
}
#: Entries checked per slice when verifying order, so temporaries stay small.
_SLICE = 1 << 22
#: Bytes per read when a file is checksummed without being mapped.
_READ = 1 << 22


def _error(path: Any, message: str) -> LtsFormatError:
    return LtsFormatError(f"the saved world {os.fspath(path)!r} {message}")


# --------------------------------------------------------------------------
# saving


def _crc(arr: npt.NDArray[Any]) -> int:
    crc = 0
    flat = np.ascontiguousarray(arr).reshape(-1).view(np.uint8)
    for lo in range(0, len(flat), _READ):
        crc = zlib.crc32(flat[lo : lo + _READ].data, crc)
    return crc


def _write_array(folder: str, name: str, arr: npt.NDArray[Any]) -> dict[str, Any]:
    dtype = np.dtype(_ARRAYS[name][0])
    arr = np.ascontiguousarray(arr, dtype=dtype)
    file = f"{name}.npy"
    np.save(os.path.join(folder, file), arr, allow_pickle=False)
    size = os.path.getsize(os.path.join(folder, file))
    return {
        "file": file,
        "dtype": dtype.str,
        "shape": list(arr.shape),
        "bytes": size,
        "crc32": _crc(arr),
    }


def _is_saved_world(path: str) -> bool:
    try:
        with open(os.path.join(path, _META), "rb") as f:
            doc = json.loads(f.read(1 << 20))
    except (OSError, ValueError):
        return False
    return isinstance(doc, dict) and doc.get("format") == FORMAT


def save(C: CompiledLTS | nx.MultiDiGraph, path: str | os.PathLike[str]) -> None:
    """Save a world to a folder whose arrays :func:`load` can memory-map.

    Parameters
    ----------
    C : CompiledLTS or networkx.MultiDiGraph
        The world (a graph is compiled first). Its ``prob``, graph
        attributes and state and action labels are saved with it.
    path : str or os.PathLike
        The folder to write. It must not exist, or hold a saved world,
        which is then replaced (never anything else).

    Raises
    ------
    LtsTypeError
        If ``C`` is not a world, ``path`` not a path, or a label or graph
        attribute is of a type the format cannot write faithfully (the
        message names it): labels must be ``None``, bool, int, float, str,
        tuples, frozensets or :class:`lts.Path` of those.
    LtsError
        If ``path`` is empty, or exists and is not a saved world.
    OSError
        If the folder cannot be written.

    See Also
    --------
    load : Read it back, memory-mapped or not.
    lts.write_aut : The text format other tools read.

    Notes
    -----
    The folder holds ``world.json`` (format, version, counts, labels, graph
    attributes, and per array its file, dtype, shape, size and CRC-32),
    ``src.npy``, ``act.npy``, ``dst.npy`` (``int32``), ``prob.npy``
    (``float64``, when the world has ``prob``), and the state labels:
    nothing for ``0..n-1``, ``states.npy`` (``int64``) for other integer
    labels, ``states.json`` (encoded labels, with its size and CRC-32)
    otherwise. It is written under a temporary name and renamed, so a
    reader never sees half a world. ``O(m + n)``: one pass over each array.

    Examples
    --------
    >>> import os, tempfile
    >>> import lts
    >>> C = lts.compile(lts.from_transitions([("off", "press", "on"), ("on", "press", "off")]))
    >>> folder = os.path.join(tempfile.mkdtemp(), "switch.lts")
    >>> lts.save(C, folder)
    >>> sorted(os.listdir(folder))
    ['act.npy', 'dst.npy', 'src.npy', 'states.json', 'world.json']
    >>> D = lts.load(folder)
    >>> D.states, D.actions, D.dst.tolist()
    (['off', 'on'], ['press'], [1, 0])
    """
    if not isinstance(C, CompiledLTS):
        C = compile(check_world(C))
    target = os.fspath(require_path(path, "the saved world's path"))
    if os.path.exists(target) and not _is_saved_world(target):
        raise LtsError(
            f"{target!r} exists and is not a saved world; save() replaces only saved worlds"
        )
    # Labels first: a label the format cannot write fails before any file.
    states_kind: dict[str, Any]
    states_doc = None
    codes = None
    if isinstance(C.states, IntegerStates) and C.states.range is not None:
        states_kind = {"kind": "range", "start": C.states.range.start}
    elif isinstance(C.states, IntegerStates) or (
        C.n_states and all(type(s) is int for s in C.states)
    ):
        if isinstance(C.states, IntegerStates):
            arr = C.states.array
        else:
            arr = np.fromiter(C.states, dtype=np.int64, count=C.n_states)
        if len(arr) and int(arr[0]) == 0 and bool((np.diff(arr) == 1).all()):
            states_kind = {"kind": "range", "start": 0}
        else:
            states_kind = {"kind": "codes"}
            codes = arr
    else:
        states_kind = {"kind": "labels", "file": _STATES_JSON}
        states_doc = json.dumps(encode_all(C.states, "state"), allow_nan=False).encode()
    actions = encode_all(C.actions, "action")
    graph = encode(dict(C.graph), "graph attribute", attribute=True)

    parent = os.path.dirname(os.path.abspath(target))
    tmp = tempfile.mkdtemp(prefix=".saving-", dir=parent)
    try:
        arrays = {name: _write_array(tmp, name, getattr(C, name)) for name in ("src", "act", "dst")}
        if C.prob is not None:
            arrays["prob"] = _write_array(tmp, "prob", C.prob)
        if codes is not None:
            arrays["states"] = _write_array(tmp, "states", codes)
        if states_doc is not None:
            with open(os.path.join(tmp, _STATES_JSON), "wb") as f:
                f.write(states_doc)
            states_kind["bytes"] = len(states_doc)
            states_kind["crc32"] = zlib.crc32(states_doc)
        meta = {
            "format": FORMAT,
            "version": FORMAT_VERSION,
            "n_states": C.n_states,
            "n_actions": C.n_actions,
            "n_transitions": C.n_transitions,
            "duplicates": int(C.duplicates),
            "states": states_kind,
            "actions": actions,
            "graph": graph,
            "arrays": arrays,
        }
        with open(os.path.join(tmp, _META), "w", encoding="utf-8") as f:
            json.dump(meta, f, allow_nan=False, indent=1)
        if os.path.exists(target):
            old = tempfile.mkdtemp(prefix=".replaced-", dir=parent)
            os.rename(target, os.path.join(old, "world"))
            os.rename(tmp, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.rename(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


# --------------------------------------------------------------------------
# loading


class _Spec(NamedTuple):
    """One array's entry in ``world.json``, checked."""

    name: str
    file: str
    dtype: np.dtype[Any]
    length: int
    size: int
    crc32: int


def _int(doc: dict[str, Any], key: str, path: Any, *, where: str = "") -> int:
    value = doc.get(key)
    if type(value) is not int or value < 0:
        raise _error(path, f"has no count {key!r}{where} (got {value!r})")
    return value


def _specs(doc: dict[str, Any], path: Any, n: int, m: int) -> dict[str, _Spec]:
    arrays = doc.get("arrays")
    if not isinstance(arrays, dict):
        raise _error(path, "has no 'arrays' table in world.json")
    unknown = set(arrays) - set(_ARRAYS)
    if unknown:
        raise _error(path, f"lists arrays this reader does not know: {sorted(unknown)}")
    specs = {}
    for name, entry in arrays.items():
        if not isinstance(entry, dict):
            raise _error(path, f"has no entry for the array {name!r}")
        dtype, by_transition = _ARRAYS[name]
        where = f" for the array {name!r}"
        if entry.get("dtype") != dtype:
            raise _error(path, f"gives dtype {entry.get('dtype')!r}{where}, expected {dtype!r}")
        if entry.get("shape") != [m if by_transition else n]:
            raise _error(
                path,
                f"gives shape {entry.get('shape')!r}{where}, expected "
                f"[{m if by_transition else n}]",
            )
        file = entry.get("file")
        if file != f"{name}.npy":
            raise _error(path, f"names the file {file!r}{where}, expected '{name}.npy'")
        size = _int(entry, "bytes", path, where=where)
        crc = _int(entry, "crc32", path, where=where)
        specs[name] = _Spec(name, file, np.dtype(dtype), m if by_transition else n, size, crc)
    for name in ("src", "act", "dst"):
        if name not in specs:
            raise _error(path, f"has no array {name!r}")
    return specs


def _open_npy(path: Any, spec: _Spec) -> tuple[Any, int]:
    """The open file and its data offset, its ``.npy`` header and size checked."""
    file = os.path.join(os.fspath(path), spec.file)
    try:
        f = open(file, "rb")  # noqa: SIM115 - returned open, closed by the caller
    except FileNotFoundError:
        raise _error(path, f"is missing {spec.file}") from None
    try:
        size = os.fstat(f.fileno()).st_size
        if size != spec.size:
            raise _error(
                path,
                f"has {spec.file} of {size} bytes, but world.json records {spec.size} "
                "(truncated or replaced)",
            )
        try:
            version = np.lib.format.read_magic(f)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(f)
            elif version == (2, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(f)
            else:
                raise ValueError(f"unknown .npy version {version}")
        except Exception as err:  # numpy raises several kinds for a bad header
            raise _error(path, f"has a {spec.file} that is not a .npy file ({err})") from None
        if dtype != spec.dtype or shape != (spec.length,) or fortran:
            raise _error(
                path,
                f"has {spec.file} of dtype {dtype.str} and shape {shape}, expected "
                f"{spec.dtype.str} and ({spec.length},)",
            )
        offset = f.tell()
        if offset + spec.length * spec.dtype.itemsize != size:
            raise _error(path, f"has {spec.file} whose size does not match its header")
    except BaseException:
        f.close()
        raise
    return f, offset


class _Store:
    """The arrays of a saved world: mapped or read, verified once each."""

    def __init__(self, path: Any, specs: dict[str, _Spec], n: int, k: int, mmap: bool) -> None:
        self.path = path
        self.specs = specs
        self.n, self.k = n, k
        self.mmap = mmap
        self.arrays: dict[str, npt.NDArray[Any]] = {}
        self.offsets: dict[str, int] = {}
        for name, spec in specs.items():
            f, offset = _open_npy(path, spec)
            with f:
                self.offsets[name] = offset
                if not mmap:
                    data = np.fromfile(f, dtype=spec.dtype, count=spec.length)
                    if len(data) != spec.length:  # pragma: no cover - the size was checked
                        raise _error(path, f"has a short {spec.file}")
                    self.arrays[name] = data
        self.verified: set[str] = set()
        # For a memory-mapped world: which fields it has read, and its prob.
        self.loaded: set[str] = set()
        self.given_prob: npt.NDArray[np.float64] | None = None

    def raw(self, name: str) -> npt.NDArray[Any]:
        """The array, mapped (or read) but not yet verified."""
        if name not in self.arrays:
            spec = self.specs[name]
            if spec.length == 0:
                self.arrays[name] = np.empty(0, dtype=spec.dtype)
            else:
                mapped = np.memmap(
                    os.path.join(os.fspath(self.path), spec.file),
                    dtype=spec.dtype,
                    mode="r",
                    offset=self.offsets[name],
                    shape=(spec.length,),
                )
                self.arrays[name] = np.asarray(mapped)  # a plain ndarray over the mapping
        return self.arrays[name]

    def _check_crc(self, name: str) -> None:
        arr = self.raw(name)
        if _crc(arr) != self.specs[name].crc32:
            raise _error(self.path, f"has {self.specs[name].file} whose CRC-32 does not match")

    def transitions(self) -> tuple[npt.NDArray[np.int32], ...]:
        """``src``, ``act``, ``dst``, verified: checksums, ranges, order."""
        names = ("src", "act", "dst")
        if "src" not in self.verified:
            for name in names:
                self._check_crc(name)
            src, act, dst = (self.raw(name) for name in names)
            for name, arr, bound in (
                ("src", src, self.n),
                ("act", act, self.k),
                ("dst", dst, self.n),
            ):
                if len(arr) and (int(arr.min()) < 0 or int(arr.max()) >= bound):
                    raise _error(self.path, f"has {name}.npy with an index outside 0..{bound - 1}")
            _check_order(self.path, src, act, dst)
            self.verified.update(names)
        return tuple(self.raw(name) for name in names)

    def verified_array(self, name: str) -> npt.NDArray[Any]:
        if name not in self.verified:
            self._check_crc(name)
            self.verified.add(name)
        return self.raw(name)


def _check_order(path: Any, src: Any, act: Any, dst: Any) -> None:
    """Transitions strictly increasing by ``(src, act, dst)``: sorted, no repeats."""
    m = len(src)
    for lo in range(0, max(m - 1, 0), _SLICE):
        hi = min(lo + _SLICE + 1, m)
        ds = np.diff(src[lo:hi].astype(np.int64))
        da = np.diff(act[lo:hi].astype(np.int64))
        dd = np.diff(dst[lo:hi].astype(np.int64))
        bad = (ds < 0) | ((ds == 0) & ((da < 0) | ((da == 0) & (dd <= 0))))
        if bad.any():
            k = lo + int(np.flatnonzero(bad)[0]) + 1
            raise _error(
                path,
                f"has transitions out of order or repeated at position {k} "
                "(a saved world's are sorted by source, action and target)",
            )


def _offsets(src: npt.NDArray[np.int32], n: int) -> npt.NDArray[np.int64]:
    """CSR offsets of sorted sources over ``0..n-1`` (counted a slice at a time)."""
    out = np.zeros(n + 1, dtype=np.int64)
    for lo in range(0, len(src), max(_SLICE, n)):
        out[1:] += np.bincount(src[lo : lo + max(_SLICE, n)], minlength=n)
    np.cumsum(out, out=out)
    return out


class _Lazy:
    """A transition array of a loaded world: verified and stored on first use."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.slot = CompiledLTS.__dict__[name]  # the base class's storage for it

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        if obj is None:
            return self
        store = obj._store
        if store is not None and self.name not in store.loaded:
            if self.name == "out_ptr":
                value = _offsets(obj.src, obj.n_states)
            else:
                value = dict(zip(("src", "act", "dst"), store.transitions(), strict=True))[
                    self.name
                ]
            self.slot.__set__(obj, value)
            store.loaded.add(self.name)
        return self.slot.__get__(obj, owner)

    def __set__(self, obj: Any, value: Any) -> None:
        self.slot.__set__(obj, value)
        if obj._store is not None:
            obj._store.loaded.add(self.name)


class _MappedLTS(CompiledLTS):
    """A :class:`CompiledLTS` whose arrays are read (and verified) from disk on first use."""

    __slots__ = ("_store",)

    _store: _Store | None

    src = _Lazy("src")
    act = _Lazy("act")
    dst = _Lazy("dst")
    out_ptr = _Lazy("out_ptr")

    @property
    def prob(self) -> Any:
        store = self._store
        if store is not None and "prob" not in store.loaded:
            if "prob" in store.specs:
                arr = store.verified_array("prob")
                arr = arr.view()
                arr.setflags(write=False)
                store.given_prob = arr
            store.loaded.add("prob")
        if store is not None and store.given_prob is not None:
            return store.given_prob
        return CompiledLTS.prob.fget(self)  # type: ignore[attr-defined]

    @prob.setter
    def prob(self, value: Any) -> None:
        CompiledLTS.prob.fset(self, value)  # type: ignore[attr-defined]
        if self._store is not None:
            self._store.loaded.add("prob")
            self._store.given_prob = None

    @property
    def n_transitions(self) -> int:
        """The number of transitions (from the metadata until the arrays are read)."""
        store = self._store
        if store is not None and "src" not in store.loaded:
            return store.specs["src"].length
        return len(self.src)

    def __reduce__(self) -> tuple[Any, ...]:
        # A plain world, the arrays read: a copy need not keep the files.
        return (
            _rebuild,
            (
                self.states,
                self.actions,
                np.array(self.src),
                np.array(self.act),
                np.array(self.dst),
                dict(self.graph),
                self.duplicates,
                None if self.prob is None else np.array(self.prob),
            ),
        )


# To every caller it is a CompiledLTS, so messages that name a world's type say so.
_MappedLTS.__name__ = _MappedLTS.__qualname__ = "CompiledLTS"


def _rebuild(
    states: Sequence[Hashable],
    actions: list[Hashable],
    src: Any,
    act: Any,
    dst: Any,
    graph: dict[Any, Any],
    duplicates: int,
    prob: Any,
) -> CompiledLTS:
    C = CompiledLTS(
        states, actions, src, act, dst, graph=graph, duplicates=duplicates, presorted=True
    )
    C.prob = prob
    return C


def _read_meta(path: Any) -> dict[str, Any]:
    file = os.path.join(os.fspath(path), _META)
    if not os.path.isdir(path):
        if os.path.exists(path):
            raise _error(path, "is not a folder (a saved world is a folder with world.json)")
        raise FileNotFoundError(f"no saved world at {os.fspath(path)!r}")
    try:
        with open(file, "rb") as f:
            raw = f.read()
    except FileNotFoundError:
        raise _error(path, "has no world.json") from None
    try:
        doc = json.loads(raw)
    except (ValueError, RecursionError) as err:
        raise _error(path, f"has a world.json that is not JSON ({err})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise _error(path, f"has a world.json without format {FORMAT!r}")
    if doc.get("version") != FORMAT_VERSION:
        raise _error(
            path, f"has version {doc.get('version')!r}; this reader knows {FORMAT_VERSION}"
        )
    return doc


def _states(doc: dict[str, Any], path: Any, n: int, store: _Store) -> Any:
    kind = doc.get("states")
    if not isinstance(kind, dict):
        raise _error(path, "has no 'states' entry")
    if kind.get("kind") == "range":
        start = kind.get("start")
        if type(start) is not int:
            raise _error(path, f"gives the range of states a start of {start!r}")
        if "states" in store.specs:
            raise _error(path, "has states.npy beside a range of states")
        return range(start, start + n)
    if kind.get("kind") == "codes":
        if "states" not in store.specs:
            raise _error(path, "has integer states but no states.npy")
        return IntegerStates(store.verified_array("states"))
    if kind.get("kind") == "labels":
        if kind.get("file") != _STATES_JSON:
            raise _error(path, f"names the states file {kind.get('file')!r}")
        file = os.path.join(os.fspath(path), _STATES_JSON)
        try:
            with open(file, "rb") as f:
                raw = f.read()
        except FileNotFoundError:
            raise _error(path, f"is missing {_STATES_JSON}") from None
        if len(raw) != kind.get("bytes") or zlib.crc32(raw) != kind.get("crc32"):
            raise _error(path, f"has {_STATES_JSON} whose size or CRC-32 does not match")
        try:
            labels = decode_all(json.loads(raw), "state")
        except (ValueError, RecursionError) as err:
            raise _error(path, f"has a bad {_STATES_JSON}: {err}") from None
        if len(labels) != n:
            raise _error(path, f"names {len(labels)} states in {_STATES_JSON}, not {n}")
        if len(set(labels)) != n:
            raise _error(path, f"names two states alike in {_STATES_JSON}")
        return labels
    raise _error(path, f"gives the states an unknown kind {kind.get('kind')!r}")


def load(path: str | os.PathLike[str], *, mmap: bool = False) -> CompiledLTS:
    """Load a world that :func:`save` wrote.

    Parameters
    ----------
    path : str or os.PathLike
        The saved world's folder.
    mmap : bool, default False
        Memory-map the arrays instead of reading them: loading then reads
        ``world.json`` and the labels only, and each array is read (and
        verified) when a question first touches it; the operating system
        keeps in memory the parts in use.

    Returns
    -------
    CompiledLTS
        The world saved: the same states, actions, transitions, ``prob``,
        ``duplicates`` and graph attributes.

    Raises
    ------
    LtsFormatError
        If the folder is not a saved world of this version, a file is
        missing, truncated or of another size, dtype or shape than recorded,
        a checksum fails, an index is out of range or the transitions are
        not in order. With ``mmap=True`` the checks of an array's content
        (checksum, ranges, order) come when it is first used, so the error
        may come from that first use.
    LtsTypeError
        If ``path`` is not a path or ``mmap`` not a bool.
    FileNotFoundError
        If nothing is at ``path``.

    See Also
    --------
    save : Write one.
    lts.read_aut : Parse a text file instead.

    Notes
    -----
    Without ``mmap``: ``O(m + n)`` to read and verify. With it: ``O(n_labels)``
    to load (the labels decoded, integer labels and the arrays mapped); the
    first use of the transitions costs one verifying pass over them, and
    the CSR offsets (``out_ptr``), the backward index and the pairs are
    computed when first used, as for any compiled world.

    Examples
    --------
    >>> import io, os, tempfile
    >>> import lts
    >>> text = "des (0, 3, 3)\\n(0, a, 1)\\n(1, b, 2)\\n(2, a, 0)\\n"
    >>> C = lts.read_aut(io.StringIO(text), compiled=True)
    >>> folder = os.path.join(tempfile.mkdtemp(), "ring.lts")
    >>> lts.save(C, folder)
    >>> D = lts.load(folder, mmap=True)
    >>> D.n_states, D.n_transitions, D.graph["initial"]
    (3, 3, 0)
    >>> D.dst.tolist(), D.actions
    ([1, 2, 0], ['a', 'b'])
    """
    require_path(path, "the saved world's path")
    if not isinstance(mmap, bool):
        raise LtsTypeError(f"mmap must be True or False, got {mmap!r}")
    doc = _read_meta(path)
    n = _int(doc, "n_states", path)
    k = _int(doc, "n_actions", path)
    m = _int(doc, "n_transitions", path)
    duplicates = _int(doc, "duplicates", path)
    if n > np.iinfo(np.int32).max:
        raise _error(path, f"declares {n} states, more than int32 indices hold")
    specs = _specs(doc, path, n, m)
    try:
        actions = decode_all(doc.get("actions"), "action")
        graph = decode(doc.get("graph"), "graph attribute", attribute=True)
    except LtsFormatError as err:
        raise _error(path, f"holds a bad label: {err}") from None
    if len(actions) != k or len(set(actions)) != k:
        raise _error(path, f"lists {len(actions)} actions (some alike?), expected {k} distinct")
    if not isinstance(graph, dict):
        raise _error(path, "has no dictionary of graph attributes")
    store = _Store(path, specs, n, k, mmap)
    states = _states(doc, path, n, store)
    if not mmap:
        src, act, dst = store.transitions()
        C = CompiledLTS(
            states, actions, src, act, dst, graph=graph, duplicates=duplicates, presorted=True
        )
        if "prob" in specs:
            C.prob = store.verified_array("prob")
        return C
    C = _MappedLTS.__new__(_MappedLTS)
    C._store = None
    empty = np.empty(0, dtype=np.int32)
    # The base class sets up its own fields (on no transitions and no
    # states); the arrays and states are then those of the store.
    CompiledLTS.__init__(C, [], actions, empty, empty, empty, graph=graph, presorted=True)
    C.duplicates = duplicates
    C.states = IntegerStates(states) if isinstance(states, range) else states
    C._store = store
    return C
