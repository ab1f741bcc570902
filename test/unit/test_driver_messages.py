"""The drivers' message classes we build at run time have the drivers' type names and md5 sums,
so our nodes connect to the real bebop_autonomy / ardrone_autonomy, and round-trip their bytes."""

import io

import pytest

from wind_turbine_inspection.drones.driver_message_definitions import DRIVER_MESSAGES
from wind_turbine_inspection.drones.driver_messages import UnknownMessageType, generated_message_class, message_class

# md5 sums as the drivers' own generated code states them
KNOWN_MD5 = {
    "bebop_msgs/Ardrone3PilotingStateFlyingStateChanged": "f628b761a9125ace909b8b2c789eb09e",
    "bebop_msgs/CommonCommonStateBatteryStateChanged": "951b528c732f1981c7e11a1c57775136",
    "ardrone_autonomy/Navdata": "e1169f766234363125ac62c9a3f87eeb",
}


@pytest.mark.parametrize("type_name", sorted(KNOWN_MD5))
def test_generated_classes_match_the_drivers(type_name):
    cls = generated_message_class(type_name)
    assert cls._type == type_name
    assert cls._md5sum == KNOWN_MD5[type_name] == DRIVER_MESSAGES[type_name].md5
    assert cls._has_header


def test_bebop_state_constants_and_round_trip():
    cls = generated_message_class("bebop_msgs/Ardrone3PilotingStateFlyingStateChanged")
    assert (cls.state_landed, cls.state_hovering, cls.state_emergency_landing) == (0, 2, 8)
    msg = cls(state=cls.state_flying)
    msg.header.frame_id = "base_link"
    buffer = io.BytesIO()
    msg.serialize(buffer)
    back = cls().deserialize(buffer.getvalue())
    assert back.state == 3 and back.header.frame_id == "base_link"


def test_navdata_round_trip_with_arrays():
    cls = generated_message_class("ardrone_autonomy/Navdata")
    msg = cls(state=4, batteryPercent=71.5, altd=1200, tags_count=2, tags_xc=[10, 20])
    buffer = io.BytesIO()
    msg.serialize(buffer)
    back = cls().deserialize(buffer.getvalue())
    assert (back.state, back.batteryPercent, back.altd, list(back.tags_xc)) == (4, 71.5, 1200, [10, 20])


def test_standard_types_resolve_and_unknown_ones_fail_clearly():
    assert message_class("geometry_msgs/Twist")._type == "geometry_msgs/Twist"
    with pytest.raises(UnknownMessageType, match="dji_sdk/FlightStatus"):
        message_class("dji_sdk/FlightStatus")
