import os

from hypothesis import settings

# CI runs the property tests with a fixed seed so that a run is reproducible;
# locally they explore new examples each time.
settings.register_profile("ci", derandomize=True, deadline=None)
if os.environ.get("CI"):
    settings.load_profile("ci")
