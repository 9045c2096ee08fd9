"""Messages as text: the part of rosidl_runtime_py that `paip topic echo` reimplements."""
from nav_msgs.msg import OccupancyGrid
import pytest
import yaml

from paip_bringup.message_text import message_class, select_field, to_plain, to_yaml
from paip_msgs.msg import InteractionObject, ObjectArray


def test_type_names_resolve_to_classes():
    assert message_class('paip_msgs/msg/ObjectArray') is ObjectArray
    assert message_class('nav_msgs/OccupancyGrid') is OccupancyGrid
    with pytest.raises(ValueError, match='not installed'):
        message_class('paip_msgs/msg/NoSuchThing')
    with pytest.raises(ValueError, match='not a message type name'):
        message_class('ObjectArray')


def test_nested_message_round_trips_through_yaml():
    msg = ObjectArray()
    msg.header.frame_id = 'world'
    obj = InteractionObject(id=7, state=InteractionObject.MODELLED, trace=0.25)
    obj.theta[:] = [120.0, 3.5, 2.0]
    msg.objects.append(obj)
    data = yaml.safe_load(to_yaml(msg))
    assert data['header']['frame_id'] == 'world'
    assert data['objects'][0]['id'] == 7
    assert data['objects'][0]['theta'] == [120.0, 3.5, 2.0]
    assert data['objects'][0]['state'] == InteractionObject.MODELLED


def test_fields_and_array_elision():
    grid = OccupancyGrid()
    grid.info.width = 3
    grid.data = [0, 100, -1]
    assert to_plain(select_field(grid, 'info.width')) == 3
    assert to_plain(grid)['data'] == [0, 100, -1]
    assert to_plain(grid, no_arrays=True)['data'] == '<sequence of length 3>'
    with pytest.raises(ValueError, match="no field 'depth'"):
        select_field(grid, 'info.depth')
