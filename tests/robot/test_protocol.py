"""The Khepera II serial protocol: encoding and strict parsing (SPEC §6)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from robot import protocol as kp
from robot.errors import CommandRejected, ProtocolError, RobotError

# A well-formed reply to each command, as the firmware sends it.
GOOD_REPLIES = {
    "B": b"b,5.02,5\r\n",
    "C": b"c\r\n",
    "D": b"d\r\n",
    "E": b"e,5,-127\r\n",
    "G": b"g\r\n",
    "H": b"h,-2147483648,2147483647\r\n",
    "K": b"k,1,1,0,0,0,-12\r\n",
    "L": b"l\r\n",
    "N": b"n,0,1,2,3,1023,1000,50,7\r\n",
    "O": b"o,500,500,500,500,500,500,500,500\r\n",
}


class TestEncode:
    @pytest.mark.parametrize(
        ("letter", "args", "data"),
        [
            ("B", (), b"B\r"),
            ("C", (100, -100), b"C,100,-100\r"),
            ("D", (-127, 127), b"D,-127,127\r"),
            ("E", (), b"E\r"),
            ("G", (0, -5), b"G,0,-5\r"),
            ("H", (), b"H\r"),
            ("K", (), b"K\r"),
            ("L", (1, 2), b"L,1,2\r"),
            ("N", (), b"N\r"),
            ("O", (), b"O\r"),
        ],
    )
    def test_every_command(self, letter: str, args: tuple[int, ...], data: bytes) -> None:
        assert kp.encode_command(letter, *args) == data
        assert kp.parse_command(data[:-1]) == (letter, args)

    @pytest.mark.parametrize(
        ("letter", "args", "match"),
        [
            ("X", (), "unknown command 'X'"),
            ("h", (), "unknown command"),
            ("C", (1,), "takes 2 arguments, got 1"),
            ("H", (1,), "takes 0 arguments, got 1"),
            ("D", (128, 0), "must lie in -127..127, got 128"),
            ("C", (2**31, 0), "must lie in"),
            ("L", (2, 0), "argument 1 of 'L'"),
            ("L", (0, 3), "argument 2 of 'L'"),
            ("C", (1.5, 0), "must be integers"),
            ("C", (True, 0), "must be integers"),
        ],
    )
    def test_bad_commands(self, letter: str, args: tuple, match: str) -> None:
        with pytest.raises(kp.CommandError, match=match):
            kp.encode_command(letter, *args)

    def test_every_command_of_the_spec_is_known(self) -> None:
        assert set(kp.COMMANDS) == set("BCDEGHKLNO")


class TestSafeToRepeat:
    def test_reads_and_absolute_setters_are_safe_motion_is_not(self) -> None:
        safe = {
            letter: kp.COMMANDS[letter].safe_to_repeat(args)
            for letter, args in [
                ("B", ()),
                ("E", ()),
                ("H", ()),
                ("K", ()),
                ("N", ()),
                ("O", ()),
                ("G", (1, 2)),
            ]
        }
        assert all(safe.values())
        assert not kp.COMMANDS["C"].safe_to_repeat((0, 0))
        assert not kp.COMMANDS["D"].safe_to_repeat((1, 0))
        assert kp.COMMANDS["D"].safe_to_repeat((0, 0))
        assert kp.COMMANDS["L"].safe_to_repeat((0, 1))
        assert not kp.COMMANDS["L"].safe_to_repeat((0, 2))  # a toggle twice is no toggle


class TestParseReply:
    @pytest.mark.parametrize("letter", sorted(set(GOOD_REPLIES) - {"B"}))
    def test_good_replies(self, letter: str) -> None:
        values = kp.parse_reply(letter, GOOD_REPLIES[letter])
        spec = kp.COMMANDS[letter]
        assert spec.fields is not None and len(values) == len(spec.fields)

    def test_values(self) -> None:
        assert kp.parse_reply("H", GOOD_REPLIES["H"]) == (-(2**31), 2**31 - 1)
        assert kp.parse_reply("N", GOOD_REPLIES["N"]) == (0, 1, 2, 3, 1023, 1000, 50, 7)
        status = kp.MotionStatus(*kp.parse_reply("K", GOOD_REPLIES["K"]))
        assert (status.left_on_target, status.right_error, status.on_target) == (1, -12, False)

    @pytest.mark.parametrize(
        ("letter", "data", "match"),
        [
            ("H", b"h,1,2\n", "CR LF"),
            ("H", b"h,1,2\r", "CR LF"),
            ("H", b"h,1,2", "CR LF"),
            ("H", b"", "CR LF"),
            ("H", b"h,1\r\nh,1,2\r\n", "more than one line"),
            ("H", b"e,1,2\r\n", "must start with 'h'"),
            ("H", b"H,1,2\r\n", "must start with 'h'"),
            ("H", b"hh,1,2\r\n", "must start with 'h'"),
            ("H", b"z,Protocol error\r\n", "error line"),
            ("H", b"h,1\r\n", "2 fields, got 1"),
            ("H", b"h,1,2,3\r\n", "2 fields, got 3"),
            ("H", b"h,1,2,\r\n", "2 fields, got 3"),
            ("C", b"c,\r\n", "0 fields, got 1"),
            ("H", b"h,+1,2\r\n", "not a decimal integer"),
            ("H", b"h,01,2\r\n", "not a decimal integer"),
            ("H", b"h, 1,2\r\n", "not a decimal integer"),
            ("H", b"h,1.0,2\r\n", "not a decimal integer"),
            ("H", b"h,0x1,2\r\n", "not a decimal integer"),
            ("H", b"h,,2\r\n", "not a decimal integer"),
            ("H", b"h,1,\xb2\r\n", "not a decimal integer"),
            ("H", b"h,-,2\r\n", "not a decimal integer"),
            ("H", b"h,-0,2\r\n", "not a decimal integer"),
            ("H", b"h,2147483648,0\r\n", "must lie in"),
            ("N", b"n,0,1,2,3,1024,1000,50,7\r\n", r"field 5 .* must lie in 0..1023, got 1024"),
            ("N", b"n,-1,1,2,3,4,1000,50,7\r\n", "must lie in 0..1023"),
            ("K", b"k,2,1,0,0,0,-12\r\n", "must lie in 0..1"),
            ("E", b"e,128,0\r\n", "must lie in -127..127"),
        ],
    )
    def test_malformed_replies_raise_with_the_bytes(
        self, letter: str, data: bytes, match: str
    ) -> None:
        with pytest.raises(ProtocolError, match=match) as info:
            kp.parse_reply(letter, data)
        assert info.value.received == data

    def test_versions(self) -> None:
        assert kp.parse_version_reply(GOOD_REPLIES["B"]) == ("5.02", "5")
        for bad in (b"b,5.02\r\n", b"b,5.02,x\r\n", b"b,5.,5\r\n", b"c,5,5\r\n", b"b,5,5"):
            with pytest.raises(ProtocolError) as info:
                kp.parse_version_reply(bad)
            assert info.value.received == bad
        with pytest.raises(kp.CommandError, match="parse_version_reply"):
            kp.parse_reply("B", GOOD_REPLIES["B"])


def _fields(letter: str) -> st.SearchStrategy[tuple[int, ...]]:
    spec = kp.COMMANDS[letter]
    assert spec.fields is not None
    return st.tuples(*(st.integers(lo, hi) for lo, hi in spec.fields))


_INT_LETTERS = sorted(set(kp.COMMANDS) - {"B"})


class TestProperties:
    @given(st.sampled_from(_INT_LETTERS).flatmap(lambda c: st.tuples(st.just(c), _fields(c))))
    def test_format_then_parse_is_the_identity(self, case: tuple[str, tuple[int, ...]]) -> None:
        letter, fields = case
        assert kp.parse_reply(letter, kp.format_reply(letter.lower(), *fields)) == fields

    @given(
        st.sampled_from(_INT_LETTERS),
        st.data(),
        st.integers(0, 200),
        st.integers(1, 255),
    )
    def test_a_corrupted_byte_is_rejected_or_gives_in_range_values(
        self, letter: str, data: st.DataObject, where: int, mask: int
    ) -> None:
        good = kp.format_reply(letter.lower(), *data.draw(_fields(letter)))
        i = where % len(good)
        bad = good[:i] + bytes([good[i] ^ mask]) + good[i + 1 :]
        try:
            values = kp.parse_reply(letter, bad)
        except ProtocolError as err:
            assert err.received == bad
        else:  # a digit garbled into a digit: well formed, in range
            spec = kp.COMMANDS[letter]
            assert spec.fields is not None
            assert all(lo <= v <= hi for v, (lo, hi) in zip(values, spec.fields, strict=True))

    @given(st.sampled_from(sorted(kp.COMMANDS)), st.binary(max_size=60))
    def test_arbitrary_bytes_only_ever_raise_protocol_error(self, letter: str, data: bytes) -> None:
        parse = kp.parse_version_reply if letter == "B" else (lambda d: kp.parse_reply(letter, d))
        try:
            parse(data)
        except ProtocolError as err:
            assert err.received == data

    @given(st.binary(max_size=40))
    def test_the_firmware_side_only_ever_raises_command_error(self, line: bytes) -> None:
        try:
            letter, args = kp.parse_command(line)
        except kp.CommandError as err:
            assert err.received == line
        else:
            assert kp.encode_command(letter, *args) == line + b"\r"


def test_wire_time_counts_eleven_bits_a_byte() -> None:
    assert kp.wire_time(9600, baudrate=9600) == pytest.approx(11.0)
    assert kp.wire_time(3) == pytest.approx(33 / 9600)


class TestErrorsOfTheBoundary:
    def test_an_error_line_is_a_rejected_command(self) -> None:
        for line in (kp.PROTOCOL_ERROR, kp.UNKNOWN_COMMAND):
            with pytest.raises(CommandRejected, match="error line") as info:
                kp.parse_reply("C", line)
            assert info.value.received == line
            assert isinstance(info.value, ProtocolError)

    @pytest.mark.parametrize(
        ("call", "error"),
        [
            (lambda: kp.encode_command("H", 1.0), TypeError),
            (lambda: kp.encode_command("C", None, 1), TypeError),
            (lambda: kp.encode_command(None), ValueError),  # type: ignore[arg-type]
            (lambda: kp.parse_reply("X", b"x\r\n"), ValueError),
            (lambda: kp.parse_reply(["H"], b"h,1,2\r\n"), ValueError),  # type: ignore[arg-type]
            (lambda: kp.parse_reply("H", "h,1,2\r\n"), TypeError),  # type: ignore[arg-type]
            (lambda: kp.parse_version_reply(None), TypeError),  # type: ignore[arg-type]
            (lambda: kp.parse_command("H"), TypeError),  # type: ignore[arg-type]
        ],
    )
    def test_bad_arguments_raise_command_errors(self, call: object, error: type) -> None:
        with pytest.raises(kp.CommandError) as info:
            call()  # type: ignore[operator]
        assert isinstance(info.value, error) and isinstance(info.value, RobotError)


@st.composite
def _reply_and_position(draw: st.DrawFn) -> tuple[str, bytes, int]:
    letter = draw(st.sampled_from(["E", "H", "K", "N", "O"]))
    spec = kp.COMMANDS[letter]
    assert spec.fields is not None
    values = [draw(st.integers(lo, hi)) for lo, hi in spec.fields]
    data = kp.format_reply(letter.lower(), *values)
    return letter, data, draw(st.integers(0, len(data) - 1))


class TestLostBytes:
    @given(_reply_and_position())
    def test_a_lost_byte_is_rejected_or_shortens_a_field(
        self, case: tuple[str, bytes, int]
    ) -> None:
        # Why the driver's consensus trusts the longest value seen for a field:
        # a reply that lost a byte and still parses has a field that got shorter.
        letter, data, i = case
        good = kp.parse_reply(letter, data)
        try:
            lost = kp.parse_reply(letter, data[:i] + data[i + 1 :])
        except ProtocolError:
            return
        shorter = [len(str(a)) < len(str(b)) for a, b in zip(lost, good, strict=True)]
        assert sum(shorter) == 1
        assert all(a == b for a, b, s in zip(lost, good, shorter, strict=True) if not s)
