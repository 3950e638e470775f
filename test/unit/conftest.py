"""pytest configuration of the unit suite; test/support/ (test-only helpers) on sys.path."""

import os
import sys

from hypothesis import HealthCheck, settings

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "support"))

# The machines here have 2 shared cores: timing-based health checks and deadlines would fail at
# random under load, so properties are judged on their inputs only.
settings.register_profile("hybrid_sa", deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("hybrid_sa")
