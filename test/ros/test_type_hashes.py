"""The frozen type-hash table matches rosbags' computation for every type we put on the wire."""
from prehensile_push.ros.type_hashes import TYPE_HASHES

from type_hash_source import computed_hashes


def test_frozen_type_hashes_match_rosbags():
    assert TYPE_HASHES == computed_hashes()


def test_known_jazzy_hash():
    # geometry_msgs/msg/WrenchStamped as `ros2 topic info -v` prints it on Jazzy.
    assert TYPE_HASHES["geometry_msgs/msg/WrenchStamped"] == (
        "RIHS01_8dc3deaf06b2ab281f9f9a742a8961c328ca7cec16e3fd6586d3a5c83fa78f77")
