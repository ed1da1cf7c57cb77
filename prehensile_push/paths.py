"""Where the package's shared files (config/, launch/) are.

In the source tree, under the pip prefix, or in the ament share directory.
"""
import sys
from pathlib import Path

PACKAGE = "prehensile_push"


def share_dir() -> Path:
    """Return the directory of config/ and launch/, whichever way the package was installed."""
    source_tree = Path(__file__).resolve().parent.parent
    if (source_tree / "config").is_dir() and (source_tree / "package.xml").is_file():
        return source_tree
    prefix_share = Path(sys.prefix) / "share" / PACKAGE
    if (prefix_share / "config").is_dir():
        return prefix_share
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(PACKAGE))
    except Exception:  # not a ROS install either
        raise FileNotFoundError(
            f"cannot find {PACKAGE}'s config/: not in the source tree, {prefix_share}, "
            "nor the ament index") from None


def config_file(name: str) -> Path:
    return share_dir() / "config" / name


def scenario_file(name_or_path: str) -> Path:
    """Find a scenario by path, or by name in config/scenarios/ ('p1_to_minus45' or '...yaml')."""
    path = Path(name_or_path)
    if path.exists():
        return path
    stem = path.name if path.suffix else path.name + ".yaml"
    candidate = share_dir() / "config" / "scenarios" / stem
    return candidate if candidate.exists() else path
