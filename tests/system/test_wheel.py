"""The wheel a user installs: built from this tree, installed without extras into a clean
virtual environment, and used from a folder outside the repository.

It checks what ``pip install lianpu`` promises: the banks and example data are inside the
package, a makeup renders (Python and the command line), the optional packages are absent
and asking for one of their features names the extra, and the install is light: at most
10 MB more than its core dependencies alone, measured in a second clean environment
with the same pinned versions.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from paths import ROOT

LOCK = ROOT / "constraints.txt"
CORE = ["numpy", "opencv-python-headless", "scikit-image", "scipy", "defusedxml",
        "tinycss2", "cssselect2"]
MAX_EXTRA_BYTES = 10 * 2**20

pytestmark = pytest.mark.slow


def _run(*command, cwd=None, env=None) -> str:
    result = subprocess.run([str(c) for c in command], cwd=cwd, env=env, capture_output=True,
                            text=True)
    assert result.returncode == 0, (f"{' '.join(map(str, command))} failed "
                                    f"({result.returncode}):\n{result.stdout}\n{result.stderr}")
    return result.stdout


def _venv(folder: Path, *requirements) -> Path:
    """A clean virtual environment with ``requirements`` at the pinned versions."""
    _run(sys.executable, "-m", "venv", folder)
    python = folder / "bin" / "python"
    _run(python, "-m", "pip", "install", "-q", "--disable-pip-version-check", "-c", LOCK,
         *requirements)
    return python


def _site_packages_bytes(python: Path) -> int:
    site = _run(python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])")
    # Both environments hold the same pip, so it cancels out of the difference.
    return sum(os.lstat(os.path.join(folder, f)).st_size
               for folder, _, files in os.walk(site.strip()) for f in files)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    dist = tmp_path_factory.mktemp("dist")
    # Its own build folder, so the editable install's build is left alone; the build tools
    # come from the test environment (pinned), not from a fresh download.
    _run(sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation",
         "--disable-pip-version-check", "-w", dist,
         "--config-settings=build-dir=build/wheel-test", ROOT, cwd=ROOT)
    (found,) = dist.glob("lianpu-*.whl")
    return found


def test_wheel_installs_light_and_renders_outside_the_repository(wheel, tmp_path):
    python = _venv(tmp_path / "lianpu-venv", wheel)
    elsewhere = tmp_path / "work"
    elsewhere.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("LIANPU_", "PYTHON"))}
    script = """
import importlib.util, lianpu
from lianpu.render.files import rasterize_makeup, write_render
assert "site-packages" in lianpu.__file__, lianpu.__file__
makeup = lianpu.PatternBank().makeup("guan_yu")
image = rasterize_makeup(lianpu.express(makeup, "angry"), 96)
assert image.shape == (120, 96, 4) and image[..., 3].max() == 255
write_render(makeup, "guan_yu.svg")
assert len(lianpu.read_au_file(lianpu.data.sample_track_file())) == 100
for module in ("matplotlib", "ipywidgets", "imageio_ffmpeg", "tqdm", "pandas", "distributed"):
    assert importlib.util.find_spec(module) is None, module + " came without an extra"
try:
    import lianpu.render.plot
    lianpu.render.plot.plot(makeup)
except lianpu.MissingExtraError as e:
    assert 'pip install "lianpu[plot]"' in str(e), e
else:
    raise AssertionError("lianpu.render.plot worked without matplotlib")
print(lianpu.__version__)
"""
    version = _run(python, "-c", script, cwd=elsewhere, env=env).strip()
    assert version == _run(sys.executable, "-c", "import lianpu; print(lianpu.__version__)")\
        .strip()
    lianpu_cli = python.parent / "lianpu"
    assert _run(lianpu_cli, "--version", cwd=elsewhere, env=env).strip() == f"lianpu {version}"
    _run(lianpu_cli, "render", "--makeup", "bao_zheng", "-o", "bao_zheng.png", "--size", "64",
         cwd=elsewhere, env=env)
    assert (elsewhere / "bao_zheng.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (elsewhere / "guan_yu.svg").stat().st_size > 1000

    core_only = _venv(tmp_path / "core-venv", *CORE)
    with_lianpu, without = _site_packages_bytes(python), _site_packages_bytes(core_only)
    extra = with_lianpu - without
    print(f"site-packages: lianpu without extras {with_lianpu / 2**20:.1f} MB, its core "
          f"dependencies alone {without / 2**20:.1f} MB: {extra / 2**20:.2f} MB more")
    assert extra <= MAX_EXTRA_BYTES, f"{extra / 2**20:.1f} MB over the core dependencies"
