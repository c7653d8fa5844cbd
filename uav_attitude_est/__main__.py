import sys

from uav_attitude_est.tools.cli import main

sys.exit(main())
