"""Parameters, names, remapping, the in-process executor: semantics and bad input."""
import subprocess
import sys
import textwrap

import pytest

import prehensile_push.ros as ros
from prehensile_push.ros.parameters import ParameterError


@pytest.fixture
def inproc():
    ctx = ros.init([], backend="inproc")
    yield ctx
    ros.shutdown(ctx)


def gain_descriptor():
    return ros.ParameterDescriptor(
        description="force gain (N)",
        floating_point_range=[ros.FloatingPointRange(from_value=0.0, to_value=10.0)])


def test_params_file_then_p_override_then_remap_and_namespace(tmp_path, inproc):
    params = tmp_path / "p.yaml"
    params.write_text(textwrap.dedent("""
        /**:
          ros__parameters:
            gain: 1.0
            label: wildcard
        ctl:
          ros__parameters:
            gain: 2.0
            limits: {low: 0.5}
    """))
    node = ros.Node("ctl", cli_args=["--ros-args", "--params-file", str(params),
                                     "-p", "label:=cli",
                                     "-r", "in:=/remapped", "-r", "__ns:=/robot"])
    assert node.declare_parameter("gain", 0.0, gain_descriptor()).value == 2.0
    assert node.declare_parameter("label", "").value == "cli"
    assert node.declare_parameter("limits.low", 0.0).value == 0.5
    assert node.declare_parameter("untouched", 7).value == 7
    assert node.get_namespace() == "/robot"
    assert node.resolve_topic_name("in") == "/remapped"
    assert node.resolve_topic_name("out") == "/robot/out"
    assert node.resolve_topic_name("~/state") == "/robot/ctl/state"
    renamed = ros.Node("ctl", cli_args=["--ros-args", "-r", "__node:=other"])
    assert renamed.get_name() == "other"


def test_out_of_range_wrong_type_and_malformed_file_name_the_culprit(tmp_path, inproc):
    node = ros.Node("ctl", cli_args=["--ros-args", "-p", "gain:=12.0"])
    with pytest.raises(ParameterError, match=r"node 'ctl', parameter 'gain'.*outside its range"):
        node.declare_parameter("gain", 1.0, gain_descriptor())
    node = ros.Node("ctl2", cli_args=["--ros-args", "-p", "gain:=3"])
    with pytest.raises(ParameterError, match=r"parameter 'gain'.*expected DOUBLE, got INTEGER"):
        node.declare_parameter("gain", 1.0)
    bad = tmp_path / "bad.yaml"
    bad.write_text("ctl:\n  ros__parameters: [1, 2\n")
    with pytest.raises(ParameterError, match=r"params file .*bad.yaml: not valid YAML"):
        ros.Node("ctl", cli_args=["--ros-args", "--params-file", str(bad)])
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text("ctl:\n  ros__parameters:\n    gain: {nested: [1, 'a']}\n")
    node = ros.Node("ctl", cli_args=["--ros-args", "--params-file", str(unknown)])
    with pytest.raises(ParameterError, match=r"unknown.yaml.*unsupported parameter value"):
        node.declare_parameter("gain.nested", [1.0])


def test_bad_parameter_exits_nonzero_with_one_clear_line(tmp_path):
    script = textwrap.dedent("""
        import sys
        import prehensile_push.ros as ros
        from prehensile_push.ros.runner import run_node
        class N(ros.Node):
            def __init__(self):
                super().__init__("ctl")
                self.declare_parameter("gain", 1.0, ros.ParameterDescriptor(
                    floating_point_range=[ros.FloatingPointRange(from_value=0.0, to_value=10.0)]))
        sys.exit(run_node(N, sys.argv[1:]))
    """)
    result = subprocess.run([sys.executable, "-c", script, "--ros-args", "-p", "gain:=-1.0"],
                            capture_output=True, text=True, timeout=60,
                            env={"PREHENSILE_PUSH_BACKEND": "inproc", **__import__("os").environ})
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert "node 'ctl', parameter 'gain'" in result.stderr and "outside its range" in result.stderr


class Clocked(ros.Node):
    """Publishes /clock at 1 kHz on (virtual) wall time, plus a counter."""

    def __init__(self):
        super().__init__("clock_source")
        self.clock_pub = self.create_publisher(ros.ClockMsg, "/clock", 10)
        self.data_pub = self.create_publisher(ros.Float64, "/data", 10)
        self.sim_ns = 0
        self.message = ros.Float64()
        self.create_timer(0.001, self.step)

    def step(self):
        self.sim_ns += 1_000_000
        self.message.data = self.sim_ns * 1e-9
        self.data_pub.publish(self.message)  # reused object: subscribers still get their own copy
        self.clock_pub.publish(ros.ClockMsg(clock=ros.Time(nanoseconds=self.sim_ns).to_msg()))


class Consumer(ros.Node):
    def __init__(self, depth=10):
        super().__init__("consumer", cli_args=["--ros-args", "-p", "use_sim_time:=true"])
        self.received, self.ticks = [], []
        self.create_subscription(ros.Float64, "/data", self.received.append, depth)
        self.create_timer(0.01, lambda: self.ticks.append(
            (self.get_clock().now().nanoseconds,
             self.received[-1].data if self.received else None)))


def run_lockstep(seconds=1.0):
    ctx = ros.init([], backend="inproc")
    Clocked()
    consumer = Consumer()
    ctx.spin(timeout_s=seconds + 1e-6)
    ros.shutdown(ctx)
    return consumer


def test_inproc_sim_time_timer_fires_100_times_per_second_and_is_deterministic():
    first, second = run_lockstep(), run_lockstep()
    assert len(first.ticks) == 100
    assert [t for t, _ in first.ticks] == [10_000_000 * (i + 1) for i in range(100)]
    assert len(first.received) == 1000  # every message delivered, in order
    assert [m.data for m in first.received] == [(i + 1) * 1_000_000 * 1e-9 for i in range(1000)]
    assert first.ticks == second.ticks
    assert [m.data for m in first.received] == [m.data for m in second.received]


def test_inproc_latching_depth_and_qos_matching(inproc):
    talker = ros.Node("talker")
    latched = talker.create_publisher(ros.String, "/surface", ros.qos_profile_latched)
    latched.publish(ros.String(data="old"))
    latched.publish(ros.String(data="new"))  # depth 1: only the last is kept for late joiners
    best_effort = talker.create_publisher(ros.String, "/be", ros.qos_profile_sensor_data)
    listener = ros.Node("listener")
    late, volatile_late, reliable_on_be = [], [], []
    listener.create_subscription(ros.String, "/surface", lambda m: late.append(m.data),
                                 ros.qos_profile_latched)
    listener.create_subscription(ros.String, "/surface",
                                 lambda m: volatile_late.append(m.data), 10)
    listener.create_subscription(ros.String, "/be", lambda m: reliable_on_be.append(m.data), 10)
    best_effort.publish(ros.String(data="x"))
    inproc.spin_once()
    assert late == ["new"]
    assert volatile_late == []  # a volatile subscriber gets no history
    assert reliable_on_be == []  # RELIABLE request vs BEST_EFFORT offer: no match, as in DDS
    shallow = []
    listener.create_subscription(ros.String, "/burst", lambda m: shallow.append(m.data), 2)
    burst = talker.create_publisher(ros.String, "/burst", 10)
    for i in range(5):
        burst.publish(ros.String(data=str(i)))
    inproc.spin_once()
    assert shallow == ["3", "4"]        # KEEP_LAST 2


def test_malformed_message_never_kills_the_subscriber(inproc):
    node = ros.Node("listener")
    got = []
    sub = node.create_subscription(ros.WrenchStamped, "/w", got.append, 10)
    sub.impl.push(b"\x00\x01\x00\x00\x05")  # truncated CDR
    sub.impl.push(ros.WrenchStamped().serialize())
    inproc.spin_once()
    assert sub.malformed_count == 1 and len(got) == 1


def test_publish_refuses_the_wrong_type(inproc):
    pub = ros.Node("talker").create_publisher(ros.String, "/s", 10)
    with pytest.raises(TypeError, match="takes String"):
        pub.publish(ros.Float64())


def test_an_error_escaping_spin_after_shutdown_is_a_clean_stop_and_before_it_is_not(monkeypatch):
    """rclpy's SIGINT handler can shut the context down mid-take (`ros2 launch` stopping).

    The RuntimeError then escaping spin is the stop that was asked for (exit 0); the same error
    while the context is up is a real fault and must propagate.
    """
    from prehensile_push.ros import runner

    def spin_that_fails(_node):
        raise RuntimeError("Unable to convert call argument to Python object")

    monkeypatch.setattr(runner, "init", lambda args=None: None)
    monkeypatch.setattr(runner, "shutdown", lambda: None)
    monkeypatch.setattr(runner, "_sigterm_as_interrupt", lambda: None)
    monkeypatch.setattr(runner, "_ignore_stop_signals", lambda: None)
    monkeypatch.setattr(runner, "spin", spin_that_fails)
    monkeypatch.setattr(runner, "ok", lambda: False)
    assert runner.run_node(lambda: None) == 0
    monkeypatch.setattr(runner, "ok", lambda: True)
    with pytest.raises(RuntimeError, match="Unable to convert"):
        runner.run_node(lambda: None)
