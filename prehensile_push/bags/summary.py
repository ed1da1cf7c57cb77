"""The summary section of an MCAP file and its footer, as the bag writer ends a bag with.

Grouped records (Schemas, Channels, Statistics, ChunkIndexes, MetadataIndex), one
SummaryOffset per group, and the Footer with the CRC of the summary (MCAP specification,
"Summary Section" and "Footer").
"""
import zlib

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
