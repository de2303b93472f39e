"""Test-wide settings: quick hypothesis runs; fixed examples under CI, fresh ones locally."""

import os

from hypothesis import HealthCheck, settings

settings.register_profile("project", max_examples=40, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow],
                          derandomize=bool(os.environ.get("CI")))
settings.load_profile("project")
