"""record_dataset from the command line: a bag rosbag accepts, and one clear line for bad input."""

import subprocess

import pytest
import rosbag


def record(*args, timeout=120):
    return subprocess.run(["rosrun", "wind_turbine_inspection", "record_dataset", *args], capture_output=True,
                          text=True, timeout=timeout)


def test_writes_a_bag_that_rosbag_reads(tmp_path):
    out = tmp_path / "orbit.bag"
    result = record("--scenario", "paper_real", "--trajectory", "orbit", "--interface", "ardrone2", "--out", str(out),
                    "--duration", "0.5", "--camera-rate", "10", "--depth-rate", "0", "--compression", "bz2")
    assert result.returncode == 0, result.stderr
    info = subprocess.run(["rosbag", "info", "--yaml", str(out)], capture_output=True, text=True)
    assert info.returncode == 0, info.stderr
    with rosbag.Bag(str(out)) as bag:
        topics = bag.get_type_and_topic_info().topics
        assert topics["/ardrone/front/image_raw"].message_count == 6
        assert "/sim/depth" not in topics
        assert topics["/ardrone/odometry"].msg_type == "nav_msgs/Odometry"
        assert topics["/ardrone/navdata"].msg_type == "ardrone_autonomy/Navdata"
        navdata = [msg for _, msg, _ in bag.read_messages(topics=["/ardrone/navdata"])]
        assert len(navdata) == 3  # 5 Hz over 0.5 s
        assert all(m.state == 4 and m.altd > 500 for m in navdata)  # hovering; the orbit flies above 0.5 m
        assert bag.get_compression_info().compression == "bz2"
    assert not list(tmp_path.glob("*.partial"))


@pytest.mark.parametrize("args, words", [
    (["--scenario", "nowhere", "--trajectory", "hover"], "no scenario 'nowhere'"),
    (["--scenario", "paper_sim", "--trajectory", "loop"], "unknown trajectory 'loop'"),
    (["--scenario", "paper_sim", "--trajectory", "/none/such.csv"], "cannot read"),
    (["--scenario", "paper_sim", "--trajectory", "hover", "--duration", "-1"], "duration must be > 0"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, args, words):
    result = record(*args, "--out", str(tmp_path / "x.bag"))
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and words in result.stderr, result.stderr
    assert not list(tmp_path.iterdir())


def test_unwritable_output_exits_2(tmp_path):
    result = record("--scenario", "paper_sim", "--trajectory", "hover", "--out", str(tmp_path / "no" / "x.bag"))
    assert result.returncode == 2 and "cannot write" in result.stderr and result.stderr.count("\n") == 1
