"""``python -m traj5455_ros.cli``: the same as the ``traj5455`` command."""

from traj5455_ros.cli import main

raise SystemExit(main())
