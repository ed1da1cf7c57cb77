"""Reading a run's phase log."""


def phase_at(result: dict, t_s: float) -> tuple[str | None, str | None]:
    """(phase, primitive) of the task at sim time t_s [s], from the results' phase log."""
    current = (None, None)
    for entry in result["phases"]:
        if entry["t_s"] > t_s:
            break
        current = (entry["phase"], entry["primitive"])
    return current
