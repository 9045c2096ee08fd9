"""ParamSpec declarations: rclpy enforces types and ranges, refusals name what is allowed."""
import pytest
import rclpy
from rclpy.context import Context
from rclpy.node import Node
from rclpy.parameter import Parameter

from paip_bringup.params import ParameterError, ParamSpec, declare_parameters, recorded_parameters

SPECS = (
    ParamSpec('force_limit_n', 15.0, 'Contact force limit, N.', min=0.0, max=100.0),
    ParamSpec('grid_size', 100, 'Cells per side.', min=8, max=1024),
    ParamSpec('mode', 'lockstep', 'Stepping mode.', choices=('lockstep', 'paced')),
    ParamSpec('gui', False, 'Show the window.'),
)


@pytest.fixture
def context():
    ctx = Context()
    rclpy.init(context=ctx, domain_id=0)
    yield ctx
    ctx.try_shutdown()


def make_node(context, overrides):
    return Node('params_probe', context=context, start_parameter_services=False,
                parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()])


def test_defaults_and_overrides_are_returned(context):
    node = make_node(context, {'force_limit_n': 20.0})
    values = declare_parameters(node, SPECS)
    assert values.force_limit_n == 20.0
    assert values.grid_size == 100 and values.mode == 'lockstep' and values.gui is False
    descriptor = node.describe_parameter('force_limit_n')
    assert descriptor.description == 'Contact force limit, N.'
    assert descriptor.floating_point_range[0].to_value == 100.0
    node.destroy_node()


@pytest.mark.parametrize('overrides, needle', [
    ({'force_limit_n': 500.0}, "'force_limit_n' refused"),
    ({'force_limit_n': 'high'}, "'force_limit_n' refused"),
    ({'grid_size': 2}, "'grid_size' refused"),
    ({'mode': 'warp'}, "'mode' refused: 'warp' is not a str in ['lockstep', 'paced']"),
])
def test_bad_start_up_values_raise_a_clear_error(context, overrides, needle):
    node = make_node(context, overrides)
    with pytest.raises(ParameterError) as error:
        declare_parameters(node, SPECS)
    assert needle in str(error.value)
    node.destroy_node()


def test_runtime_set_out_of_range_is_refused_and_value_kept(context):
    node = make_node(context, {})
    declare_parameters(node, SPECS)
    result = node.set_parameters([Parameter('force_limit_n', value=-1.0)])[0]
    assert not result.successful
    assert node.get_parameter('force_limit_n').value == 15.0
    node.destroy_node()


def test_recorded_parameters_are_the_episode_over_the_defaults_and_the_overrides_over_both():
    document = {'impedance_controller': {'ros__parameters': {
        'force_limit_n': 25.0, 'use_sim_time': True}}, 'other_node': {'ros__parameters': {
            'grid_size': 7}}}
    p = recorded_parameters(SPECS, document, 'impedance_controller', ['mode=paced'])
    assert p.force_limit_n == 25.0 and p.grid_size == 100          # its own section only
    assert p.mode == 'paced' and p.gui is False
    assert not hasattr(p, 'use_sim_time')                          # not in the table
    with pytest.raises(ParameterError, match="no parameter 'gain'"):
        recorded_parameters(SPECS, document, 'impedance_controller', ['gain=3'])
