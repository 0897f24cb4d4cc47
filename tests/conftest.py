"""Test-suite settings shared by every file, and golden-image helpers (SSIM, regenerate flag)."""

import os
from pathlib import Path

import cv2
import numpy as np
import pytest
from hypothesis import settings
from skimage.metrics import structural_similarity

# CI runs the property tests derandomized, so that a run is repeatable and a failure can be
# reproduced from its log; on a developer's machine they explore fresh examples each run.
settings.register_profile("ci", derandomize=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

GOLDEN = Path(__file__).parent / "golden"
REGENERATE = os.environ.get("LIANPU_REGENERATE_GOLDEN") == "1"


def _premultiplied(image: np.ndarray) -> np.ndarray:
    """RGB over white, so transparent pixels compare by what they show."""
    img = image.astype(np.float64)
    if img.shape[2] == 4:
        a = img[..., 3:] / 255.0
        img = img[..., :3] * a + 255.0 * (1 - a)
    return img


class Golden:
    """``golden(name, image)``: compare with tests/golden/<name>.png (SSIM and PSNR).

    With ``LIANPU_REGENERATE_GOLDEN=1`` the file is (re)written instead and the test passes.
    Golden images are kept small (at most 256 px on a side).
    """

    def __call__(self, name: str, image: np.ndarray, *, min_ssim: float = 0.98,
                 min_psnr: float = 30.0) -> None:
        assert max(image.shape[:2]) <= 256, "golden images stay small: at most 256 px"
        path = GOLDEN / f"{name}.png"
        if REGENERATE:
            GOLDEN.mkdir(exist_ok=True)
            code = cv2.COLOR_RGBA2BGRA if image.shape[2] == 4 else cv2.COLOR_RGB2BGR
            assert cv2.imwrite(str(path), cv2.cvtColor(image, code))
            return
        assert path.is_file(), (f"{path} missing: run the tests once with "
                                "LIANPU_REGENERATE_GOLDEN=1 and review the image")
        want = cv2.imread(str(path), cv2.IMREAD_UNCHANGED)
        code = cv2.COLOR_BGRA2RGBA if want.shape[2] == 4 else cv2.COLOR_BGR2RGB
        want = cv2.cvtColor(want, code)
        assert want.shape == image.shape, f"{name}: shape {image.shape}, golden {want.shape}"
        a, b = _premultiplied(image), _premultiplied(want)
        ssim = structural_similarity(a, b, channel_axis=2, data_range=255.0)
        mse = np.mean((a - b) ** 2)
        psnr = float("inf") if mse == 0 else 10 * np.log10(255.0**2 / mse)
        assert ssim >= min_ssim and psnr >= min_psnr, (
            f"{name}: SSIM {ssim:.4f} (>= {min_ssim}), PSNR {psnr:.1f} dB (>= {min_psnr}) "
            f"against {path}; if the change is intended, regenerate with "
            "LIANPU_REGENERATE_GOLDEN=1")


@pytest.fixture
def golden():
    return Golden()
