"""`prehensile-push container`: the command line that puts several nodes in one process."""
import signal

import pytest

from prehensile_push.launching.container import container_main, parse_groups
from prehensile_push.launching.processes import process_commands
from prehensile_push.launching.run import RunOptions


def test_groups_keep_each_nodes_own_arguments():
    argv = ["--node", "a", "--ros-args", "-p", "x:=1", "--node", "b", "--node", "c", "-r", "q:=r"]
    assert parse_groups(argv) == [("a", ["--ros-args", "-p", "x:=1"]), ("b", []),
                                  ("c", ["-r", "q:=r"])]


@pytest.mark.parametrize("argv", [[], ["-p", "x:=1"], ["--node"]])
def test_malformed_command_lines_are_refused(argv):
    with pytest.raises(ValueError):
        parse_groups(argv)


def test_an_unknown_node_is_a_configuration_error(capsys):
    # container_main ignores SIGINT/SIGTERM on its way out, as a node process does; restore them,
    # or every process this test session starts later inherits the ignored signals
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        assert container_main(["--node", "no_such_node"]) == 2
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)
    assert "no_such_node" in capsys.readouterr().err


def test_containers_layout_starts_every_node_once_with_its_params_file():
    commands = dict(process_commands(RunOptions(layout="containers"), {}))
    assert commands["sim_bridge"][:2] == ["run", "sim_bridge"]
    container = commands["controllers"]
    assert container[0] == "container"
    nodes = [container[i + 1] for i, token in enumerate(container) if token == "--node"]
    assert sorted(nodes) == ["admittance_controller", "ft_compensator", "grasp_controller",
                             "state_estimator", "trajectory_planner"]
    assert sum("admittance_controller.yaml" in token for token in container) == 1
