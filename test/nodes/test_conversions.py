"""Parameter specs declared on real rclpy nodes (skipped where rclpy is not installed).

The trap checked here: a parameter declared by type alone stays unset, rclpy's
get_parameters service then refuses every request that names it, and ``ros2 param dump``
(list_parameters, then get_parameters of all of them) prints ``{}`` for the whole node.
The services are called from a second node, over DDS, as ``ros2 param`` would.
"""

import pytest

rclpy = pytest.importorskip("rclpy")

from rcl_interfaces.msg import ParameterType, SetParametersResult  # noqa: E402
from rclpy.exceptions import InvalidParameterValueException  # noqa: E402
from rclpy.parameter import Parameter, parameter_value_to_python  # noqa: E402
from rclpy.parameter_client import AsyncParameterClient  # noqa: E402

from ros_environment import TIMEOUT, Session, domain_id, wait_for  # noqa: E402
from traj5455_ros.common.parameter_schema import ParameterSpec  # noqa: E402
from traj5455_ros.nodes.conversions import declare_parameters  # noqa: E402
from traj5455_ros.nodes.gantry_node import GantryNode  # noqa: E402
from traj5455_ros.nodes.planner_node import PlannerNode  # noqa: E402
from traj5455_ros.runtime.parameters import PLANNER_PARAMETERS  # noqa: E402
from traj5455_ros.simulation.gantry_parameters import GANTRY_PARAMETERS  # noqa: E402

DOMAIN = domain_id(__name__)
SPECS = (
    ParameterSpec("names", "string[]", [], "empty, read-only", read_only=True),
    ParameterSpec("points", "double[]", [], "empty, writable"),
    ParameterSpec("given", "double[]", [], "empty, read-only, overridden", read_only=True),
    ParameterSpec("rate", "double", 10.0, "a value, read-only", minimum=1.0, maximum=100.0,
                  read_only=True),
)


@pytest.fixture(scope="module")
def session():
    session = Session(DOMAIN)
    yield session
    session.close()


def dumped(session, node_name):
    """{name: ParameterValue} of every parameter of ``node_name``, as ros2 param dump reads
    them: one list_parameters, then one get_parameters of all the names."""
    client = AsyncParameterClient(session.node(f"{node_name}_reader"), node_name)
    assert client.wait_for_services(timeout_sec=TIMEOUT)
    listed = client.list_parameters()
    assert wait_for(listed.done)
    names = list(listed.result().result.names)
    values = client.get_parameters(names)
    assert wait_for(values.done)
    return dict(zip(names, values.result().values))


def test_empty_defaults_are_set_keep_their_type_and_read_only_flag(session):
    node = rclpy.create_node("declared", context=session.context,
                             parameter_overrides=[Parameter("given", value=[1.5])])
    values = declare_parameters(node, SPECS)        # before it spins, as the nodes do
    session.add(node)
    assert values == {"names": [], "points": [], "given": [1.5], "rate": 10.0}
    assert [node.describe_parameter(spec.name).read_only for spec in SPECS] == \
        [True, False, True, True]
    assert [node.describe_parameter(spec.name).type for spec in SPECS] == [
        ParameterType.PARAMETER_STRING_ARRAY, ParameterType.PARAMETER_DOUBLE_ARRAY,
        ParameterType.PARAMETER_DOUBLE_ARRAY, ParameterType.PARAMETER_DOUBLE]
    assert node.describe_parameter("names").description == "empty, read-only"
    refused = node.set_parameters([Parameter("names", value=["a"])])[0]
    assert not refused.successful and "read-only" in refused.reason
    assert node.set_parameters([Parameter("points", value=[0.5, 1.0])])[0].successful
    wrong_type = node.set_parameters([Parameter("points", value=["a"])])[0]
    assert not wrong_type.successful and "Wrong parameter type" in wrong_type.reason
    answers = dumped(session, "declared")
    assert set(answers) >= {spec.name for spec in SPECS}
    assert list(answers["names"].string_array_value) == []
    assert list(answers["points"].double_array_value) == [0.5, 1.0]


def test_a_refused_empty_default_is_an_error_naming_the_parameter(session):
    node = session.add(rclpy.create_node("refusing", context=session.context))

    def no_empty_lists(parameters):
        empty = [p.name for p in parameters if p.value == []]
        return SetParametersResult(successful=not empty, reason=f"{empty}: must not be empty")

    node.add_on_set_parameters_callback(no_empty_lists)
    with pytest.raises(InvalidParameterValueException, match="points"):
        declare_parameters(node, SPECS[1:2])


@pytest.mark.parametrize("make_node, specs", [
    (lambda context: PlannerNode(context=context,
                                 parameter_overrides=[Parameter("worker", value="thread")]),
     PLANNER_PARAMETERS),
    (lambda context: GantryNode(context=context), GANTRY_PARAMETERS),
], ids=["planner", "gantry"])
def test_ros2_param_dump_gets_every_parameter_of_the_nodes(session, make_node, specs):
    node = session.add(make_node(session.context))
    try:
        answers = dumped(session, node.get_name())
    finally:
        if isinstance(node, PlannerNode):
            node.close()        # its planning worker
    assert set(answers) >= {spec.name for spec in specs}
    overridden = {"worker": "thread"} if isinstance(node, PlannerNode) else {}
    for spec in specs:
        value = parameter_value_to_python(answers[spec.name])
        value = list(value) if spec.kind.endswith("[]") else value
        assert value == overridden.get(spec.name, spec.default), spec.name
