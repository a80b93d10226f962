"""LinuxCNC availability for the execution tests: they run when LinuxCNC is installed (and,
as root, when its unprivileged user exists: HAL refuses root); outside CI they are skipped
otherwise, in CI (CI=true, `.ci/run`) a missing LinuxCNC is a failure."""

import os
import pwd

import pytest

from postproc.linuxcnc.run import DEFAULT_USER, linuxcnc_available

IN_CI = os.environ.get("CI", "").lower() == "true"


def linuxcnc_missing() -> str | None:
    """Why LinuxCNC cannot run here, or None."""
    if not linuxcnc_available():
        return "LinuxCNC (linuxcnc-uspace) is not installed"
    if os.geteuid() == 0:
        user = os.environ.get("POSTPROC_LINUXCNC_USER", DEFAULT_USER)
        try:
            pwd.getpwnam(user)
        except KeyError:
            return f"running as root and LinuxCNC's unprivileged user {user!r} does not exist (useradd -m {user})"
    return None


@pytest.fixture(scope="session")
def linuxcnc():
    """Skip (or, in CI, fail) the test when LinuxCNC cannot run."""
    reason = linuxcnc_missing()
    if reason is not None:
        if IN_CI:
            pytest.fail(f"CI=true but {reason}")
        pytest.skip(reason)
