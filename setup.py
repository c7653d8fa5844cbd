"""ament_python package: console scripts land in lib/uav_attitude_est (setup.cfg) for `ros2 run`."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = "uav_attitude_est"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test", "test.*"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/launch", sorted(glob("launch/*.launch.py") + glob("launch/*.launch.xml"))),
    ],
    # ament convention: runtime dependencies come from rosdep (package.xml) on a ROS install and from
    # requirements.txt in a venv; the console-script wrappers must not demand PyPI distributions.
    install_requires=["setuptools"],
    zip_safe=True,
    maintainer="uav_attitude_est maintainers",
    maintainer_email="maintainers@uav-attitude-est.invalid",
    description="UAV roll/pitch estimation from an IMU: Kalman filters as ROS 2 nodes, bag replay tools",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"kf_estimator = {PACKAGE}.nodes.kf_estimator:main",
            f"inclinometer = {PACKAGE}.nodes.inclinometer:main",
            f"imu_characterizer = {PACKAGE}.nodes.imu_characterizer:main",
            f"{PACKAGE} = {PACKAGE}.tools.cli:main",
        ],
    },
)
