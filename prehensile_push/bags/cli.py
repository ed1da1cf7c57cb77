"""Command-line entry points of the bag layer that need no ROS transport."""
from __future__ import annotations

import argparse
import sys

from .reader import BagError, bag_info


def info_main(argv: list[str] | None = None) -> int:
    """``prehensile-push bag info BAG``: print the bag summary; 0 on success.

    On a bag that cannot be read prints ``error: <reason>`` (one line, no traceback) to
    stderr and returns 2; a truncated bag is summarised and returns 0 with a warning line.
    """
    parser = argparse.ArgumentParser(prog="prehensile-push bag info",
                                     description="Summarise a rosbag2 MCAP bag.")
    parser.add_argument("bag", help="bag directory or .mcap file")
    args = parser.parse_args(argv)
    try:
        info = bag_info(args.bag)
    except BagError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"error: {args.bag}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    print(info)
    return 0
