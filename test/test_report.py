"""`report` draws every figure from a bundled bag: files exist, are PNG images, and the count is right."""

from pathlib import Path

import pytest

from uav_attitude_est.data.bags import read_imu, write_bag
from uav_attitude_est.tools.cli import main

pytestmark = pytest.mark.core

BAGS = Path(__file__).resolve().parent.parent / "bags"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
WITH_REFERENCE = {
    "raw_accel.png",
    "raw_gyro.png",
    "roll.png",
    "pitch.png",
    "gyro_bias.png",
    "bode_scalar.png",
    "bode_augmented.png",
    "sweep_scalar.png",
    "sweep_augmented.png",
    "inclination_error.png",
}


def _check_pngs(out: Path, names: set[str]) -> None:
    assert {p.name for p in out.glob("*.png")} == names
    page = (out / "index.html").read_text()
    for name in names:
        data = (out / name).read_bytes()
        assert data[:8] == PNG_SIGNATURE
        width, height = int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")
        assert width > 400 and height > 300
        assert f"src='{name}'" in page
    assert page.count("<figure>") == len(names)


@pytest.mark.slow
def test_report_of_a_bundled_simulated_bag(tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", str(BAGS / "sim_E_frd"), "--out", str(out), "--calibrate"]) == 0
    captured = capsys.readouterr()
    assert "10 figures" in captured.out
    assert captured.err == ""  # progress only on a terminal (test_files.py); captured here is not one
    _check_pngs(out, WITH_REFERENCE)
    page = (out / "index.html").read_text()
    assert "Sensor statistics" in page and "Errors against the reference" in page


@pytest.mark.slow
def test_report_without_reference(tmp_path, capsys):
    imu = read_imu(BAGS / "dfjimu_data_2D_01_imu1")
    bag = write_bag(tmp_path / "imu_only", imu={"/imu/data_raw": imu})
    out = tmp_path / "report"
    assert main(["report", str(bag), "--out", str(out), "--stats-window", "0", "2"]) == 0
    _check_pngs(out, WITH_REFERENCE - {"inclination_error.png"})
    assert "Errors against the reference" not in (out / "index.html").read_text()


def test_calibrate_needs_a_window(tmp_path, capsys):
    imu = read_imu(BAGS / "sim_A_flu")
    bag = write_bag(tmp_path / "imu_only", imu={"/imu/data_raw": imu})
    assert main(["report", str(bag), "--out", str(tmp_path / "r"), "--calibrate"]) == 2
    assert "statistics window" in capsys.readouterr().err


@pytest.mark.parametrize("missing", ["/imu/other"])
def test_missing_imu_topic_is_an_error(tmp_path, capsys, missing):
    assert main(["report", str(BAGS / "sim_A_flu"), "--out", str(tmp_path / "r"), "--imu-topic", missing]) == 1
    assert "no topic" in capsys.readouterr().err
