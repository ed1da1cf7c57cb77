"""Fuzz the bag reader (bags/reader.py) with cut and corrupted MCAP files.

Properties, for a bag cut at any byte or with bytes overwritten anywhere after the magic:

* ``bag_info`` and ``read_messages`` raise :class:`BagError` or nothing -- no mcap, struct, zlib
  or lz4 exception escapes, nothing hangs;
* every message read is one that was written, unchanged (a damaged record is not passed on);
* if fewer messages come out than were written, the bag says so: ``truncated`` with a note,
  and ``read_messages`` warns (:class:`BagTruncatedWarning`).

`make test` runs a twentieth of hypothesis' default number of examples (each writes a file);
`make fuzz` (HYPOTHESIS_PROFILE=long) a twentieth of 20 000.
"""
from __future__ import annotations

import tempfile
import warnings
from pathlib import Path

from hypothesis import example, given, settings, strategies as st

from prehensile_push.bags import BagError, BagTruncatedWarning, bag_info, read_messages

from bag_samples import write_sample_bag

# Each example writes and reads a whole file: a twentieth of the profile's examples keeps the quick
# run at a few seconds. Deadline off: disk and a shared 2-core machine are slow now and then.
FUZZ = settings(max_examples=max(5, settings().max_examples // 20), deadline=None)
_DIR = Path(tempfile.mkdtemp(prefix="fuzz_bags_"))
write_sample_bag(_DIR / "full", chunk_size=2048, flush_period_s=None)
FULL = (_DIR / "full" / "full_0.mcap").read_bytes()
WRITTEN = {(m.topic, m.cdr, m.log_time_ns) for m in read_messages(_DIR / "full")}


def _read(data: bytes, name: str):
    """Return (info or None, [(topic, cdr, log time)], warned) for a damaged copy of the bag."""
    path = _DIR / name
    path.write_bytes(data)
    try:
        info = bag_info(path)
    except BagError:
        info = None
    got, warned = [], False
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            got = [(m.topic, m.cdr, m.log_time_ns) for m in read_messages(path)]
        except BagError:
            pass
        warned = any(issubclass(w.category, BagTruncatedWarning) for w in caught)
    return info, got, warned


def _check(info, got, warned, cut=False):
    if info is not None and info.truncated:
        # Scanned without the (CRC-checked) summary: MCAP checksums chunks, not the Schema and
        # Channel records outside them, so a damaged topic name there cannot be told from a
        # real one. The payloads and times are checked; the names only through the summary.
        got = [(c, t) for _n, c, t in got]
        written = {(c, t) for _n, c, t in WRITTEN}
    else:
        written = WRITTEN
    assert set(got) <= written, "a message came out that was not written (or changed)"
    assert len(got) == len(set(got)), "a message came out twice"
    if info is not None and len(got) < len(WRITTEN):
        assert warned, "messages were lost without a BagTruncatedWarning"
        if cut:  # no footer: bag_info scans, so it knows (with a summary it reads no message)
            assert info.truncated and info.truncation_note


@FUZZ
@given(st.integers(0, len(FULL) - 1))
@example(len(FULL) - 1)
@example(len(FULL) // 2)
def test_cut_bag(size):
    _check(*_read(FULL[:size], "cut.mcap"), cut=True)


@FUZZ
@given(st.lists(st.tuples(st.integers(8, len(FULL) - 1), st.integers(0, 255)), min_size=1,
                max_size=4))
@example([(6908, 1)])      # inside a chunk's data: came out as a changed message, no warning
@example([(8, 7)])         # the Header record's opcode: struct.error out of bag_info (make fuzz)
@example([(8, 0), (6364, 0)])  # Header + a Channel's topic: summary dropped, name changed
# a topic name in the summary's Channel record: mcap's reader does not check the summary's CRC,
# the name came out changed ("\x00object/pose", make fuzz in session 30)
@example([(FULL.rindex(b"/object/pose"), 0)])
def test_corrupted_bag(changes):
    data = bytearray(FULL)
    for at, byte in changes:
        data[at] = byte
    _check(*_read(bytes(data), "corrupt.mcap"))


@FUZZ
@given(st.binary(max_size=400))
def test_random_bytes_after_the_magic(tail):
    _check(*_read(b"\x89MCAP0\r\n" + tail, "random.mcap"))
