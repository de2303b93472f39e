"""The planner node over real ROS 2 (skipped where rclpy is not installed).

The node runs in this process, in a session (context, domain, executor) of this module's
own, beside a probe node; start-up and Ctrl-C are checked on subprocesses.
"""

import signal
import threading
import time

import numpy as np
import pytest

rclpy = pytest.importorskip("rclpy")

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import DurabilityPolicy, QoSProfile  # noqa: E402
from builtin_interfaces.msg import Time  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint  # noqa: E402

from node_processes import NodeProcesses  # noqa: E402
from ros_environment import TIMEOUT, Session, domain_id, wait_for  # noqa: E402
from traj5455_ros.nodes.conversions import REQUEST_QOS  # noqa: E402
from traj5455_ros.nodes.planner_node import PlannerNode  # noqa: E402
from traj5455_ros.runtime.outcome import FINAL  # noqa: E402
from traj5455_ros.runtime.parameters import SPECS  # noqa: E402

DOMAIN = domain_id(__name__)
SHORT_PATH = [0.0, 0.0, 0.0, 0.01, 0.005, 0.0, 0.02, 0.01, 0.0]    # 3 x 3, ~0.5 s
PLANNER_TOPICS = ("/traj5455_planner/joint_trajectory", "/traj5455_planner/outcome",
                  "/diagnostics")


class Probe:
    """A client node recording what the planner publishes."""

    def __init__(self, session):
        self.node = session.node("planner_probe")
        self.stream, self.plans, self.outcomes, self.diagnostics = [], [], [], []
        self.node.create_subscription(JointTrajectory, "/traj5455_planner/joint_trajectory",
                                      self.stream.append, 100)
        self.node.create_subscription(DiagnosticStatus, "/traj5455_planner/outcome",
                                      self.outcomes.append, 1000)
        self.node.create_subscription(DiagnosticArray, "/diagnostics",
                                      self.diagnostics.append, 10)
        self.requests = self.node.create_publisher(JointTrajectory,
                                                   "/traj5455_planner/via_points", REQUEST_QOS)
        self.plan = self.node.create_client(Trigger, "/traj5455_planner/plan")
        self.cancel = self.node.create_client(Trigger, "/traj5455_planner/cancel")

    def latched_plans(self):
        """A late subscriber to ~/planned_trajectory (transient local)."""
        self.node.create_subscription(
            JointTrajectory, "/traj5455_planner/planned_trajectory", self.plans.append,
            QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))

    def words(self):
        return [(status.message, {kv.key: kv.value for kv in status.values})
                for status in self.outcomes]


@pytest.fixture(scope="module")
def ros():
    session = Session(DOMAIN)
    planner = session.add(PlannerNode(context=session.context, parameter_overrides=[
        Parameter("worker", value="thread"), Parameter("via_points", value=SHORT_PATH)]))
    probe = Probe(session)
    try:
        # both ways matched before a test publishes: what nobody hears yet is lost
        assert probe.plan.wait_for_service(timeout_sec=TIMEOUT)
        assert wait_for(lambda: probe.requests.get_subscription_count() > 0)
        assert wait_for(lambda: all(probe.node.count_publishers(topic) > 0
                                    for topic in PLANNER_TOPICS))
        yield planner, probe
    finally:
        planner.close()         # first, as main() does
        session.close()


@pytest.fixture
def processes():
    started = NodeProcesses(DOMAIN)
    yield started
    started.close()


def call(client):
    future = client.call_async(Trigger.Request())
    assert wait_for(future.done)
    return future.result()


def test_parameters_are_declared_with_descriptions_ranges_and_validation(ros):
    planner, _ = ros
    rate = planner.describe_parameter("publish_rate")
    assert rate.description == SPECS["publish_rate"].description and rate.read_only
    assert (rate.floating_point_range[0].from_value, rate.floating_point_range[0].to_value) \
        == (1.0, 1000.0)
    assert planner.describe_parameter("window_size").integer_range[0].to_value == 1000
    assert list(planner.get_parameter("via_points").value) == SHORT_PATH
    refused = planner.set_parameters([Parameter("max_velocity", value=[0.1, 0.2])])[0]
    assert not refused.successful and "max_velocity: need one value or 3" in refused.reason
    assert not planner.set_parameters([Parameter("publish_rate", value=50.0)])[0].successful
    assert planner.set_parameters([Parameter("window_size", value=2)])[0].successful
    assert planner._planner.parameters.window_size == 2


def test_plan_service_streams_publishes_the_plan_and_reports_outcomes(ros):
    planner, probe = ros
    assert planner.set_parameters([Parameter("window_size", value=2)])[0].successful
    before = len(probe.outcomes)
    response = call(probe.plan)
    assert response.success, response.message
    assert "planned: total time" in response.message and "compute time" in response.message
    assert wait_for(lambda: [w for w, _ in probe.words()[before:]] == ["planned", "completed"])
    message, values = probe.words()[before]
    assert values["method"] == "5455" and float(values["total_time"]) > 0

    def at_rest_at_the_end():
        last = probe.stream[-1].points if probe.stream else []
        return last and last[0].positions.tolist() == pytest.approx([0.02, 0.01, 0.0]) \
            and all(v == 0 for point in last for v in point.velocities)

    # the outcome and the stream are separate topics: the stream's last messages may be
    # taken after the "completed" (seen on a busy machine: 4 of them by then)
    assert wait_for(at_rest_at_the_end)
    stream = list(probe.stream)
    # windows of the motion itself before the final one; how many arrive depends on the
    # machine (9 of ~100 once under colcon test in CI: the stream's density is judged by
    # the simulated-time test and benchmarks/bench_node_timing.py)
    moving = [m for m in stream[:-1] if any(v for point in m.points for v in point.velocities)]
    assert len(moving) >= 2 and stream[-1].joint_names == ["x", "y", "z"]
    stamps = [m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in stream]
    assert all(later > earlier for earlier, later in zip(stamps, stamps[1:]))
    final = stream[-1].points
    # window_size 2: the state at the stamp, then two points ahead
    assert len(final) == 3 and final[0].positions.tolist() == pytest.approx([0.02, 0.01, 0.0])
    assert all(v == 0 for point in final for v in point.velocities)
    assert [point.time_from_start.nanosec for point in final] == [0, 10_000_000, 20_000_000]
    probe.latched_plans()
    assert wait_for(lambda: probe.plans)
    assert probe.plans[-1].points[-1].positions.tolist() == pytest.approx([0.02, 0.01, 0.0])
    assert wait_for(lambda: probe.diagnostics)
    assert probe.diagnostics[-1].status[0].message in ("idle", "moving", "planning")


def test_bad_request_is_rejected_and_cancel_stops(ros):
    planner, probe = ros
    before = len(probe.outcomes)
    bad = JointTrajectory(joint_names=["x", "y", "w"],
                          points=[JointTrajectoryPoint(positions=[0.0, 0.0, 0.0])])
    probe.requests.publish(bad)
    assert wait_for(lambda: len(probe.outcomes) > before)
    message, values = probe.words()[before]
    assert message == "rejected" and "unknown joint 'w'" in values["reason"]
    assert probe.outcomes[before].level == DiagnosticStatus.ERROR
    # ~9 s at max_velocity: however busy the machine, the cancel lands during the motion
    far = JointTrajectory(joint_names=["z", "y", "x"],
                          points=[JointTrajectoryPoint(positions=[0.0, 0.2, 2.0])])
    probe.requests.publish(far)
    assert wait_for(lambda: "planned" in [w for w, _ in probe.words()[before + 1:]])
    planned = dict(probe.words()[before + 1:])["planned"]
    response = call(probe.cancel)
    assert response.success and "stopping" in response.message, response.message
    assert wait_for(lambda: "cancelled" in [w for w, _ in probe.words()[before + 1:]])
    cancelled = dict(probe.words()[before + 1:])["cancelled"]
    assert float(cancelled["at_rest_time"]) < \
        float(planned["start_time"]) + float(planned["total_time"])


def test_a_burst_of_requests_loses_none_each_ends_in_exactly_one_final_outcome(ros):
    planner, probe = ros
    before = len(probe.outcomes)
    burst = 40
    for k in range(burst):      # back to back, faster than the executor takes them
        probe.requests.publish(JointTrajectory(joint_names=["x", "y", "z"], points=[
            JointTrajectoryPoint(positions=[0.0, 0.0, 0.0]),
            JointTrajectoryPoint(positions=[0.001 * (k % 5 + 1), 0.0, 0.0])]))
    final_words = {outcome.value for outcome in FINAL}

    def finals():
        ends = {}
        for word, values in probe.words()[before:]:
            if word in final_words:
                ends.setdefault(values["request_id"], []).append(word)
        return ends

    # none may be lost; how soon all end is not the point: each newer request stops the
    # running plan's process and a fresh spare is started (~0.5 s of a core each), which
    # on a busy 2-core machine took longer than TIMEOUT for 40 (36 of 40 by then)
    assert wait_for(lambda: len(finals()) >= burst, timeout=3 * TIMEOUT), \
        f"{len(finals())} of {burst} ended"
    assert wait_for(lambda: planner._planner.status(planner._now()).message == "idle")
    ends = finals()
    seen = {values["request_id"] for _, values in probe.words()[before:]}
    assert len(seen) == burst and set(ends) == seen
    assert all(len(words) == 1 for words in ends.values()), ends
    assert ends[max(ends, key=int)] == ["completed"]        # the newest one ran


def test_under_simulated_time_the_stream_ticks_on_the_clock_topic(processes):
    """use_sim_time: the stream wakes on /clock, here running at half the wall clock's
    rate from 1000 s, and stamps the simulated grid. The planner runs in a process of its
    own, namespaced apart from the module's, as beside a simulator: in this process /clock
    would reach it through the executor shared with the probe, whose latency then delays
    every wake-up."""
    session, stop = Session(DOMAIN), threading.Event()
    rate, sim_start, period = 0.5, 1000.0, 0.01
    publisher = session.node("sim_clock").create_publisher(Clock, "/clock", 10)
    published = []      # the simulated times sent: a stalled publisher skips some periods

    def publish_clock():
        wall_start = time.monotonic()
        while not stop.is_set():
            published.append(sim_start + rate * (time.monotonic() - wall_start))
            sec, fraction = divmod(published[-1], 1.0)
            publisher.publish(Clock(clock=Time(sec=int(sec), nanosec=int(fraction * 1e9))))
            time.sleep(0.001)

    ticking = threading.Thread(target=publish_clock, daemon=True)
    ticking.start()
    planner = processes.module("planner_node", "-r", "__ns:=/sim", "-p", "use_sim_time:=true")
    try:
        probe = session.node("sim_probe")
        stream, outcomes, diagnostics = [], [], []
        probe.create_subscription(JointTrajectory, "/sim/traj5455_planner/joint_trajectory",
                                  stream.append, 1000)
        probe.create_subscription(DiagnosticStatus, "/sim/traj5455_planner/outcome",
                                  outcomes.append, 100)
        probe.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
        requests = probe.create_publisher(JointTrajectory, "/sim/traj5455_planner/via_points",
                                          REQUEST_QOS)
        # diagnostics stamped in simulated time: the planner's clock follows /clock
        assert wait_for(lambda: requests.get_subscription_count() > 0 and any(
            array.header.stamp.sec >= sim_start for array in diagnostics),
            timeout=3 * TIMEOUT), planner.output
        requests.publish(JointTrajectory(joint_names=["x", "y", "z"], points=[
            JointTrajectoryPoint(positions=[0.0, 0.0, 0.0]),
            JointTrajectoryPoint(positions=[0.02, 0.01, 0.0])]))
        words = lambda: {status.message: {kv.key: kv.value for kv in status.values}  # noqa
                         for status in outcomes}
        assert wait_for(lambda: "completed" in words(), timeout=3 * TIMEOUT), words()
        assert wait_for(lambda: len(stream) > 1 and not any(stream[-1].points[-1].velocities))
        planned = words()["planned"]
        start, total = float(planned["start_time"]), float(planned["total_time"])
        stamps = np.array([m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in stream])
        assert sim_start <= stamps[0] and stamps[0] <= start + 0.01
        assert stamps[-1] >= start + total - 0.01
        # one message per period of simulated time (20 ms of the wall clock) that /clock
        # reached, none for a period it did not reach, none repeated
        ticked = np.floor(stamps / period + 1e-6).astype(int)
        reached = np.unique(np.floor(np.array(published) / period).astype(int))
        reached = reached[(reached >= ticked[0]) & (reached <= ticked[-1])]
        assert np.all(np.diff(ticked) > 0) and set(ticked) <= set(reached)
        assert len(ticked) >= 0.9 * len(reached), (len(ticked), len(reached))
        code, output = planner.interrupt()
        assert code == 0, output
    finally:
        stop.set()
        ticking.join()
        session.close()


def test_under_simulated_time_no_clock_message_goes_through_the_executor(ros):
    """rclpy's executor dispatching a simulator's 1 kHz /clock costs a whole core
    (benchmarks/bench_sim_clock.py): the TimeSource's subscription is gone from the node
    the executor spins, while its clock runs on simulated time (set by the stream thread,
    the test above)."""
    planner, _ = ros
    node = PlannerNode(context=planner.context, namespace="sim_entities", parameter_overrides=[
        Parameter("use_sim_time", value=True), Parameter("worker", value="thread")])
    try:
        assert node.get_clock().ros_time_is_active
        assert "/clock" not in [subscription.topic_name for subscription in node.subscriptions]
    finally:
        node.close()
        node.destroy_node()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_ctrl_c_and_sigterm_exit_cleanly_with_the_process_worker(processes, signum):
    planner = processes.module("planner_node", "-p", "worker:=process")
    assert planner.wait_for_output("streaming at 100 Hz"), planner.output
    # at once, the moment most likely to catch the executor mid-way; to the node alone:
    # its worker process ignores SIGINT only once it has started
    code, output = planner.interrupt(group=False, signum=signum)
    assert code == 0, output
    assert "Traceback" not in output


def test_unusable_parameters_exit_with_a_message_not_a_traceback(processes):
    code, output = processes.module("planner_node", "-p", "max_velocity:=[0.1, 0.2]").finish()
    assert code == 1
    assert "max_velocity: need one value or 3" in output and "Traceback" not in output
