"""`report` draws every figure from a bundled bag: files exist, are PNG images, and the count is right; and
what the lines show is the estimates, the inclinometer and the reference (their data, not only the files)."""

from pathlib import Path

import numpy as np
import pytest

from uav_attitude_est import MODES, estimate
from uav_attitude_est.core.inclinometer import roll_pitch_from_accel
from uav_attitude_est.core.rotations import inclination_error, roll_pitch_from_quaternion
from uav_attitude_est.core.series import ImuSeries
from uav_attitude_est.data.bags import read_imu, read_quaternions, write_bag
from uav_attitude_est.data.topics import IMU_TOPIC, REFERENCE_TOPIC
from uav_attitude_est.sim.rotating_body import rotating_body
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


class _Plotted:
    """The lines of every figure the report saves, by file name: {file: [{label: (x, y)} per axes]}."""

    def __init__(self, monkeypatch: pytest.MonkeyPatch) -> None:
        import matplotlib.figure

        self.figures: dict[str, list[dict[str, tuple[np.ndarray, np.ndarray]]]] = {}
        original = matplotlib.figure.Figure.savefig

        def savefig(figure, fname, *args, **kwargs):
            axes = [
                {line.get_label(): (line.get_xdata(), line.get_ydata()) for line in a.get_lines()} for a in figure.axes
            ]
            self.figures[Path(fname).name] = axes
            return original(figure, fname, *args, **kwargs)

        monkeypatch.setattr(matplotlib.figure.Figure, "savefig", savefig)


def test_the_lines_drawn_are_the_estimates(tmp_path, monkeypatch, capsys):
    """What the figures show is the core's estimates, the inclinometer and the reference of the bag: the data of
    each line equals `estimate()` (degrees, time from the first sample), not only that a PNG was written."""
    body = rotating_body(50, 8.0, gyro_bias=(0.01, -0.02, 0.005))
    written = ImuSeries(100.0 + body.t, body.gyro, body.accel)
    bag = write_bag(
        tmp_path / "bag", imu={IMU_TOPIC: written}, quaternions={REFERENCE_TOPIC: (written.t, body.reference)}
    )
    plotted = _Plotted(monkeypatch)
    assert main(["report", str(bag), "--out", str(tmp_path / "report")]) == 0
    imu = read_imu(bag)  # what the report read: stamps as whole nanoseconds
    _, reference = read_quaternions(bag, REFERENCE_TOPIC)
    estimates = {mode: estimate(imu.t, imu.gyro, imu.accel, mode=mode) for mode in MODES}
    roll_ref, pitch_ref = roll_pitch_from_quaternion(reference)
    incl_roll, incl_pitch = roll_pitch_from_accel(imu.accel)
    for angle, drawn_truth, inclinometer in (("roll", roll_ref, incl_roll), ("pitch", pitch_ref, incl_pitch)):
        (lines,) = plotted.figures[f"{angle}.png"]
        for mode in MODES:
            x, y = lines[mode]
            np.testing.assert_array_equal(x, imu.t - imu.t[0])
            np.testing.assert_array_equal(y, np.degrees(getattr(estimates[mode], angle)))
        np.testing.assert_array_equal(lines["reference"][1], np.degrees(drawn_truth))
        np.testing.assert_array_equal(lines["inclinometer (eqs. 1-2)"][1], np.degrees(inclinometer))
    for axis, lines in enumerate(plotted.figures["gyro_bias.png"]):  # one axes per gyro axis, deg/s
        # every built-in mode estimates every axis (scalar's, and augmented's z, at rest only): all drawn
        for mode in MODES:
            np.testing.assert_array_equal(lines[mode][1], np.degrees(estimates[mode].gyro_bias[:, axis]))
    (errors,) = plotted.figures["inclination_error.png"]
    label = next(name for name in errors if name.startswith("batista"))
    expected = np.degrees(inclination_error(estimates["batista"].quaternion, reference))
    np.testing.assert_allclose(errors[label][1], expected, rtol=0, atol=1e-12)
