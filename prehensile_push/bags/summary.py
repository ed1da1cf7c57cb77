"""The summary section of an MCAP file and its footer, as the bag writer ends a bag with.

Grouped records (Schemas, Channels, Statistics, ChunkIndexes, MetadataIndex), one
SummaryOffset per group, and the Footer with the CRC of the summary (MCAP specification,
"Summary Section" and "Footer").
"""
import struct
import zlib
from typing import BinaryIO

from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import Footer, SummaryOffset


def summary_section(summary_start: int, groups) -> bytes:
    """Return the summary, its offsets and the Footer, to write at file offset ``summary_start``.

    :param groups: [(opcode, records)] in the order they go into the summary; empty groups get
        no SummaryOffset.
    """
    out = RecordBuilder()
    offsets: list[SummaryOffset] = []
    for opcode, records in groups:
        begin = out.count
        for record in records:
            record.write(out)
        if out.count > begin:
            offsets.append(SummaryOffset(group_opcode=opcode, group_start=summary_start + begin,
                                         group_length=out.count - begin))
    summary_offset_start = summary_start + out.count
    for offset in offsets:
        offset.write(out)
    summary = out.end()
    crc = zlib.crc32(summary + bytes([Opcode.FOOTER]) + (20).to_bytes(8, "little")
                     + summary_start.to_bytes(8, "little")
                     + summary_offset_start.to_bytes(8, "little"))
    Footer(summary_start=summary_start, summary_offset_start=summary_offset_start,
           summary_crc=crc).write(out)
    return summary + out.end()


def summary_crc_problem(file: BinaryIO, size: int, footer_and_magic: bytes) -> str | None:
    """Why a file's summary fails its Footer's CRC (None: it passes, or the writer gave none).

    ``file`` (``size`` bytes) ends in ``footer_and_magic`` (the Footer record and the magic).
    mcap 1.6's SeekingReader reads the summary without checking ``summary_crc`` (it validates
    chunks only), so a Channel record damaged there would pass as a real topic name (fuzzing:
    "/object/pose" read with a NUL for its slash); the CRC covers the summary up to and including
    the Footer's summary_offset_start (MCAP specification, "Footer").
    """
    summary_start, _offsets, expected = struct.unpack_from("<QQI", footer_and_magic, 1 + 8)
    if expected == 0:  # the writer chose not to compute it
        return None
    crc_end = size - len(footer_and_magic) + 1 + 8 + 16  # up to summary_crc
    if not 0 < summary_start < crc_end:
        return f"summary start {summary_start} outside the file ({size} bytes)"
    file.seek(summary_start)
    actual = zlib.crc32(file.read(crc_end - summary_start))
    if actual != expected:
        return f"summary CRC mismatch (0x{actual:08x}, the Footer says 0x{expected:08x})"
    return None
