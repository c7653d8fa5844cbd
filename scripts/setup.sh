# Sourced by demo.sh and test.sh (from the repository root): a .venv with requirements.txt and this
# package (editable), on PATH, and the ROS network rule for every ROS process started from here:
# discovery on localhost only, a domain id of our own, logs in a temporary folder.
PYTHON=${PYTHON:-python3}
if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
    echo "need Python 3.11 or newer; $PYTHON is $("$PYTHON" -V 2>&1)" >&2
    exit 1
fi
if [ ! -x .venv/bin/python ]; then
    "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements.txt -e .
export PATH="$PWD/.venv/bin:$PATH"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-$((41 + $$ % 20))}
ROS_LOG_DIR=$(mktemp -d -t uav_attitude_est_ros_log.XXXXXX)
export ROS_LOG_DIR
unset ROS_LOCALHOST_ONLY
