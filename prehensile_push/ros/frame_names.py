"""Frame ids that follow the node's namespace, so two arms' stacks keep their frames apart.

A node in ``/left_arm`` publishes ``left_arm/surface_task`` where the default namespace's node
publishes ``surface_task`` (tf2 frame ids carry no leading slash). ``world`` is shared by all.
"""
SHARED_FRAMES = ("world",)


def frame_id(node, frame: str) -> str:
    """Return ``frame`` prefixed with the node's namespace (``world`` unchanged)."""
    namespace = node.get_namespace().strip("/")
    if not namespace or frame in SHARED_FRAMES:
        return frame
    return f"{namespace}/{frame}"
