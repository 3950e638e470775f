"""The package's layer contract (.importlinter, issue 32): campaigns > ros > sim > control | perception |
inputs | visualization > protocol, rospy only in hybrid_sa.ros, no import cycle; checked by import-linter."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def test_every_layer_contract_is_kept():
    env = dict(os.environ, PYTHONPATH=os.path.join(ROOT, "src"))
    lint = os.path.join(os.path.dirname(sys.executable), "lint-imports")
    out = subprocess.run(
        [lint, "--config", os.path.join(ROOT, ".importlinter"), "--no-cache"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-2000:]
    assert "3 kept, 0 broken" in out.stdout


def test_the_contract_lists_every_package_of_hybrid_sa():
    """A new package under src/hybrid_sa must be given its layer (or the contract would not see it)."""
    text = open(os.path.join(ROOT, ".importlinter")).read()
    top = os.path.join(ROOT, "src", "hybrid_sa")
    packages = {n for n in os.listdir(top) if os.path.isfile(os.path.join(top, n, "__init__.py"))}
    modules = {n[:-3] for n in os.listdir(top) if n.endswith(".py") and n != "__init__.py"}
    assert {"hybrid_sa." + n for n in packages | modules} <= set(text.split()), packages | modules
