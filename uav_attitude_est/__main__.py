import sys

from uav_attitude_est.cli import main

sys.exit(main())
