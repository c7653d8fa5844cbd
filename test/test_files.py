"""Files (issue 10): outputs whole or not at all, --force, inputs never overwritten, truncated and corrupt
input bags, missing or mistyped topics; and (issue 11) bags as rosbag2 Jazzy writes them: mcap with zstd
chunks, metadata.yaml version 9, QoS profiles per topic."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import shutil
import signal
import struct
import subprocess
import termios
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from processes import Process, cli
from ros_harness import IMU_TOPIC, REFERENCE_TOPIC, write_test_bag

from uav_attitude_est.data import bags
from uav_attitude_est.data.outputs import STAGING_MARK, OutputError, StagedOutput

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    return write_test_bag(tmp_path_factory.mktemp("files") / "input", rate=100.0, duration=5.0)


@pytest.fixture(scope="module")
def long_bag(tmp_path_factory):
    """Long enough (20 000 IMU samples, 2.5 MB) that replay is still writing when its first chunk is out."""
    return write_test_bag(tmp_path_factory.mktemp("files_long") / "long", rate=1000.0, duration=20.0)


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(cli(*args), capture_output=True, text=True, timeout=300)


def _stagings(folder: Path) -> list[Path]:
    return [p for p in folder.iterdir() if STAGING_MARK in p.name]


def _wait_for_data(folder: Path, name: str, timeout: float = 300.0) -> Path:
    """The staging mcap of `name` once it holds more than its header (a chunk was written). The wait
    covers a replay that compiles its filter first: 35-50 s on an idle 2-core machine, and it timed
    out at 120 s once under a load average of 6 (session 8)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for staging in _stagings(folder):
            mcap = staging / name / f"{name}.mcap"
            if mcap.exists() and mcap.stat().st_size > 10_000:
                return mcap
        time.sleep(0.05)
    raise AssertionError(f"no data written for {name} in {folder} within {timeout} s")


# --- outputs -------------------------------------------------------------------------------------------


def test_replay_killed_leaves_no_output_and_the_next_run_is_not_blocked(long_bag, tmp_path):
    out = tmp_path / "out"
    replay = subprocess.Popen(cli("replay", str(long_bag), str(out)), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _wait_for_data(tmp_path, "out")
    replay.send_signal(signal.SIGKILL)
    replay.wait(30)
    assert not out.exists()  # nothing under the name asked for: no half bag for evaluate to trip on
    (staging,) = _stagings(tmp_path)  # the killed run's work, under a hidden temporary name
    result = _run("replay", str(long_bag), str(out))
    assert result.returncode == 0, result.stderr
    assert not staging.exists() and _stagings(tmp_path) == []  # the next run removed it
    assert bags.topics(out)["/attitude_est"].count == 20001


def test_existing_outputs_are_refused_unless_force(bag, tmp_path):
    out = tmp_path / "out"
    assert _run("replay", str(bag), str(out)).returncode == 0
    before = (out / "metadata.yaml").stat().st_mtime_ns
    result = _run("replay", str(bag), str(out), "--mode", "scalar")
    assert result.returncode == 2 and "exists already (use --force to replace it)" in result.stderr
    assert (out / "metadata.yaml").stat().st_mtime_ns == before
    result = _run("replay", str(bag), str(out), "--mode", "scalar", "--force")
    assert result.returncode == 0, result.stderr
    assert "mode 'scalar'" in result.stdout and _stagings(tmp_path) == []
    folder = tmp_path / "notes"  # not a bag: --force never deletes a folder it did not write
    folder.mkdir()
    (folder / "mine.txt").write_text("keep")
    result = _run("replay", str(bag), str(folder), "--force")
    assert result.returncode == 2 and "is not a bag: not replaced, even with --force" in result.stderr
    assert (folder / "mine.txt").read_text() == "keep"


@pytest.mark.parametrize("target", ["same", "inside"])
def test_the_input_is_never_the_output(bag, target):
    out = bag if target == "same" else bag / "out"
    result = _run("replay", str(bag), str(out), "--force")
    assert result.returncode == 2 and "the input" in result.stderr and "refused" in result.stderr
    assert len(list(bags.iter_raw(bag, [IMU_TOPIC]))) == 501  # untouched


def test_simulate_and_report_refuse_existing_outputs(tmp_path, capsys):
    from uav_attitude_est.tools.cli import main

    assert main(["simulate", "A", "--out", str(tmp_path), "--rate", "20"]) == 0
    assert main(["simulate", "A", "--out", str(tmp_path), "--rate", "20"]) == 1
    assert "exists already (use --force to replace it)" in capsys.readouterr().err
    assert main(["simulate", "A", "--out", str(tmp_path), "--rate", "10", "--force"]) == 0
    assert "at 10 Hz" in capsys.readouterr().out
    report = tmp_path / "report"
    report.mkdir()
    (report / "notes.txt").write_text("mine")
    args = ["report", str(tmp_path / "sim_A_flu"), "--out", str(report)]
    assert main(args) == 1 and "exists already" in capsys.readouterr().err
    assert main([*args, "--force"]) == 1 and "is not a report folder" in capsys.readouterr().err
    report.joinpath("notes.txt").unlink()
    report.rmdir()
    assert main(args) == 0 and (report / "index.html").exists()
    assert main([*args, "--force"]) == 0 and _stagings(tmp_path) == []


def test_a_failed_output_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError), StagedOutput(tmp_path / "out.yaml") as target:
        target.write_text("half")
        raise RuntimeError("killed")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError), bags.BagWriter(tmp_path / "bag") as writer:
        writer.write_imu("/imu", [0.0], np.zeros((1, 3)), np.zeros((2, 3)))  # a bad shape, mid-write
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(OutputError, match="nothing was written"), StagedOutput(tmp_path / "x"):
        pass


# --- record --------------------------------------------------------------------------------------------


def test_record_killed_keeps_its_partial_recording_and_sigint_closes_a_valid_bag(tmp_path):
    source = write_test_bag(tmp_path / "source", rate=1000.0, duration=30.0)
    out = tmp_path / "rec"
    recorder = Process(cli("record", str(out), IMU_TOPIC))
    play = Process(cli("play", str(source), "--topics", IMU_TOPIC, "--wait-for", IMU_TOPIC))
    try:
        mcap = _wait_for_data(tmp_path, "rec", timeout=60)
        recorder.stop(signal.SIGKILL)
    finally:
        play.stop(signal.SIGINT)
    assert not out.exists()
    staging = mcap.parent.parent
    with pytest.warns(bags.IncompleteBagWarning, match=r"truncated .* read the \d+ complete message"):
        partial = bags.read_imu(mcap.parent)  # what the killed recorder had written is readable
    assert len(partial.t) > 1000
    again = Process(cli("record", str(out), IMU_TOPIC, "--duration", "1"))
    assert again.popen.wait(30) == 0
    again.stop()
    assert f"a killed run left {str(staging)!r} (kept)" in again.output  # a recording is not made twice
    assert staging.exists()
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    _check_jazzy_metadata(meta)


# --- reading damaged inputs ----------------------------------------------------------------------------


def _truncated_copy(bag: Path, folder: Path, fraction: float, keep_metadata: bool) -> Path:
    folder.mkdir()
    data = (bag / f"{bag.name}.mcap").read_bytes()
    (folder / f"{folder.name}.mcap").write_bytes(data[: int(len(data) * fraction)])
    if keep_metadata:
        text = (bag / "metadata.yaml").read_text().replace(f"{bag.name}.mcap", f"{folder.name}.mcap")
        (folder / "metadata.yaml").write_text(text)
    return folder


@pytest.mark.parametrize("keep_metadata", [True, False])
def test_a_truncated_bag_is_read_as_far_as_it_is_complete(long_bag, tmp_path, keep_metadata):
    cut = _truncated_copy(long_bag, tmp_path / "cut", 0.5, keep_metadata)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        imu = bags.read_imu(cut)
    messages = [str(w.message) for w in caught if issubclass(w.category, bags.IncompleteBagWarning)]
    assert any("is truncated (no mcap footer" in m and "the rest is lost" in m for m in messages), messages
    assert ("has no metadata.yaml" in " ".join(messages)) == (not keep_metadata)
    full = bags.read_imu(long_bag)
    n = len(imu.t)
    assert 0.3 * len(full.t) < n < 0.7 * len(full.t)  # about the first half, complete chunks only
    np.testing.assert_array_equal(imu.gyro, full.gyro[:n])  # and exactly the recorded samples
    result = _run("replay", str(cut), str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert "warning: bag" in result.stderr and "complete message(s)" in result.stderr
    assert bags.topics(tmp_path / "out")["/attitude_est"].count == n


def test_a_bag_folder_without_metadata_is_read_from_its_storage(bag, tmp_path):
    copy = tmp_path / "input"
    shutil.copytree(bag, copy)
    (copy / "metadata.yaml").unlink()
    with pytest.warns(bags.IncompleteBagWarning, match="has no metadata.yaml"):
        imu = bags.read_imu(copy)
    assert len(imu.t) == 501


def test_corrupt_or_empty_bags_are_one_line_errors(bag, tmp_path):
    garbage = tmp_path / "garbage"
    garbage.mkdir()
    (garbage / "garbage.mcap").write_bytes(b"\x89MCAP0\r\n" + os.urandom(5000))
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("no bag here")
    for path, problem in ((garbage, "garbage.mcap"), (empty, "not one .mcap or .db3 file")):
        result = _run("replay", str(path), str(tmp_path / "out"))
        assert result.returncode == 2, result.stderr
        lines = [line for line in result.stderr.splitlines() if not line.startswith("warning:")]
        assert len(lines) == 1 and str(path) in lines[0] and problem in lines[0], result.stderr
        assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_missing_or_mistyped_topics_list_what_the_bag_has(bag, tmp_path):
    listing = f"the bag has: {REFERENCE_TOPIC} (geometry_msgs/msg/QuaternionStamped), {IMU_TOPIC} (sensor_msgs/msg/Imu)"
    for topic, problem in (("/imu", "no topic '/imu'"), (REFERENCE_TOPIC, "geometry_msgs/msg/QuaternionStamped, not")):
        result = _run("replay", str(bag), str(tmp_path / "out"), "--imu-topic", topic)
        assert result.returncode == 2
        assert problem in result.stderr and listing in result.stderr and len(result.stderr.splitlines()) == 1
    with pytest.raises(bags.BagError, match=f"is sensor_msgs/msg/Imu, expected .*; {re.escape(listing)}"):
        bags.read_quaternions(bag, IMU_TOPIC)


# --- bags as rosbag2 Jazzy writes them -----------------------------------------------------------------

QOS_KEYS = {
    "history",
    "depth",
    "reliability",
    "durability",
    "deadline",
    "lifespan",
    "liveliness",
    "liveliness_lease_duration",
    "avoid_ros_namespace_conventions",
}


def _check_jazzy_metadata(meta: dict) -> None:
    """What rosbag2 Jazzy's metadata reader (rosbag2_storage/yaml.hpp, version 9) requires of metadata.yaml:
    every field present with its type, QoS profiles as a list of maps with policies by name (an int or
    'unknown' would not give `ros2 bag play` a usable publisher)."""
    assert meta["version"] == 9
    for key in ("storage_identifier", "compression_format", "compression_mode", "ros_distro"):
        assert isinstance(meta[key], str)
    assert isinstance(meta["duration"]["nanoseconds"], int)
    assert isinstance(meta["starting_time"]["nanoseconds_since_epoch"], int)
    assert meta["custom_data"] is None or all(isinstance(v, str) for v in meta["custom_data"].values())
    assert [f["path"] for f in meta["files"]] == meta["relative_file_paths"]
    assert meta["message_count"] == sum(t["message_count"] for t in meta["topics_with_message_count"])
    for entry in meta["topics_with_message_count"]:
        topic = entry["topic_metadata"]
        assert topic["serialization_format"] == "cdr" and topic["type_description_hash"].startswith("RIHS01_")
        assert isinstance(topic["offered_qos_profiles"], list) and topic["offered_qos_profiles"], topic["name"]
        for qos in topic["offered_qos_profiles"]:
            assert set(qos) == QOS_KEYS
            assert qos["history"] in ("keep_last", "keep_all") and qos["depth"] >= 1
            assert qos["reliability"] in ("reliable", "best_effort")
            assert qos["durability"] in ("volatile", "transient_local")
            assert qos["liveliness"] in ("system_default", "automatic", "manual_by_topic")


def test_replay_writes_a_compressed_bag_with_jazzy_metadata_and_qos(bag, tmp_path):
    out = tmp_path / "out"
    assert _run("replay", str(bag), str(out)).returncode == 0
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    _check_jazzy_metadata(meta)
    topics = [e["topic_metadata"] for e in meta["topics_with_message_count"]]
    qos = {t["name"]: t["offered_qos_profiles"] for t in topics}
    assert qos[IMU_TOPIC][0]["reliability"] == "best_effort"  # a sensor topic stays sensor-data QoS
    assert qos["/attitude_est"][0] == {**qos["/attitude_est"][0], "reliability": "reliable", "depth": 10}
    with (out / "out.mcap").open("rb") as f:
        summary = make_reader(f).get_summary()
    chunks = summary.chunk_indexes
    assert {c.compression for c in chunks} == {"zstd"}  # as `ros2 bag record` with a zstd storage preset
    assert sum(c.compressed_size for c in chunks) < 0.5 * sum(c.uncompressed_size for c in chunks)


# --- progress bars -------------------------------------------------------------------------------------


def test_progress_bar_only_on_a_terminal(bag, tmp_path):
    piped = _run("replay", str(bag), str(tmp_path / "piped"))
    assert piped.returncode == 0 and piped.stderr == ""  # not a terminal: nothing extra
    primary, secondary = pty.openpty()
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal's size, not 0x0
    try:
        process = subprocess.Popen(
            cli("replay", str(bag), str(tmp_path / "tty")), stdout=subprocess.DEVNULL, stderr=secondary
        )
        os.close(secondary)
        seen = b""
        while True:
            try:
                chunk = os.read(primary, 4096)
            except OSError:  # the terminal closed with the process
                break
            if not chunk:
                break
            seen += chunk
        assert process.wait(120) == 0
    finally:
        os.close(primary)
    assert b"replay" in seen and b"msg" in seen and b"\r" in seen, seen[-500:]  # a bar, redrawn in place
