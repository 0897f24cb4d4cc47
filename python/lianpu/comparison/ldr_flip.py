"""LDR-ꟻLIP, NVIDIA's perceptual image difference, with separable filters.

After Andersson et al., "FLIP: A Difference Evaluator for Alternating Images", Proc. ACM
Comput. Graph. Interact. Tech. 3(2), HPG 2020. The perceptual difference of two sRGB
images seen at ``ppd`` pixels per degree, per pixel:

1. **Colour.** Both images go to the opponent space YCxCz (linearised CIELAB: ``Y = 116
   y / y_w - 16``, ``Cx = 500 (x / x_w - y / y_w)``, ``Cz = 200 (y / y_w - z / z_w)``, from
   linear sRGB through XYZ, white ``(1, 1, 1)``), and each channel is filtered by its
   contrast sensitivity, a sum of Gaussians ``sum_i a_i sqrt(pi / b_i) exp(-pi^2 r^2 /
   b_i)`` (``r`` in degrees; achromatic ``a = (1, 0)``, ``b = (0.0047, 1e-5)``; red-green
   ``a = (1, 0)``, ``b = (0.0053, 1e-5)``; blue-yellow ``a = (34.1, 13.5)``, ``b = (0.04,
   0.025)``) sampled on the pixel grid within a radius of ``ceil(3 sqrt(0.04 / (2 pi^2))
   ppd)`` px and normalised to sum 1. The filtered images return to linear sRGB, clamped
   to 0..1, then to CIELAB, where the Hunt effect scales the chroma: ``a, b <- 0.01 L (a,
   b)``. Their HyAB distance ``|dL| + |(da, db)|`` raised to ``qc = 0.7`` is mapped to
   0..1 piecewise linearly: ``pt = 0.95`` at ``pc = 0.4`` of ``cmax``, the distance of
   green to blue so computed.
2. **Features.** On the achromatic channel ``(Y + 16) / 116`` of each unfiltered image,
   edges (first derivative of a Gaussian) and points (second derivative), standard
   deviation ``0.5 * 0.082 * ppd`` px, radius ``ceil(3 sigma)``, each kernel's positive
   and negative weights normalised to sum 1 and -1; the feature difference is the larger
   difference of gradient magnitudes, ``(max(...) / sqrt 2) ^ 0.5``.
3. The error is ``colour ^ (1 - feature)``.

Every 2-D kernel here is separable (a Gaussian is; the blue-yellow one is a sum of two; the
feature kernels are a derivative profile times a Gaussian), so each filter is one or two
pairs of 1-D passes (``cv2.sepFilter2D``) instead of one 2-D convolution; the image edge is
repeated outward. Images are filtered and compared in float32, as by NVIDIA's
``flip-evaluator`` package, with which the maps agree within 2e-3 per pixel and 2e-4 of the
mean (tested).
"""

from __future__ import annotations

import functools
import math

import numpy as np

from lianpu.errors import InputError

__all__ = ["PPD", "FlipImage", "ldr_flip_map"]

#: FLIP's default viewing condition: a 0.7 m wide 4K display seen from 0.7 m.
PPD = 67.0

# Linear sRGB to XYZ (D65), and back.
_RGB2XYZ64 = np.array([[10135552 / 24577794, 8788810 / 24577794, 4435075 / 24577794],
                     [2613072 / 12288897, 8788810 / 12288897, 887015 / 12288897],
                     [1425312 / 73733382, 8788810 / 73733382, 70074185 / 73733382]])
_RGB2XYZ = _RGB2XYZ64.astype(np.float32)
_XYZ2RGB = np.linalg.inv(_RGB2XYZ64).astype(np.float32)
_WHITE = _RGB2XYZ64.sum(axis=1).astype(np.float32)  # XYZ of linear (1, 1, 1)
# The contrast sensitivity parameters (a1, b1, a2, b2) of Y, Cx (red-green), Cz (blue-yellow).
_CSF = ((1.0, 0.0047, 0.0, 1e-5), (1.0, 0.0053, 0.0, 1e-5), (34.1, 0.04, 13.5, 0.025))
_QC, _QF, _PC, _PT, _FEATURE_WIDTH = 0.7, 0.5, 0.4, 0.95, 0.082


def _linear(srgb: np.ndarray) -> np.ndarray:
    return np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)


#: Linear sRGB of every 8-bit value.
_LINEAR_OF_BYTE = _linear(np.arange(256) / 255.0).astype(np.float32)


def _transform(colours: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    """``matrix`` applied to every colour of ``(..., 3)``: one matrix product, not a batch."""
    return (colours.reshape(-1, 3) @ matrix.T).reshape(colours.shape)


def _ycxcz(linear_rgb: np.ndarray) -> np.ndarray:
    xyz = _transform(linear_rgb, _RGB2XYZ / _WHITE[:, None])
    return np.stack([116.0 * xyz[..., 1] - 16.0, 500.0 * (xyz[..., 0] - xyz[..., 1]),
                     200.0 * (xyz[..., 1] - xyz[..., 2])], axis=-1)


def _ycxcz_to_linear(ycxcz: np.ndarray) -> np.ndarray:
    y = (ycxcz[..., 0] + 16.0) / 116.0
    xyz = np.stack([y + ycxcz[..., 1] / 500.0, y, y - ycxcz[..., 2] / 200.0], axis=-1)
    return _transform(xyz, _XYZ2RGB * _WHITE)


def _hunt_lab(linear_rgb: np.ndarray) -> np.ndarray:
    """CIELAB with the Hunt adjustment of the chroma, from linear sRGB."""
    import cv2

    # Linear sRGB 0..1 times the matrix's positive entries: t >= 0, where OpenCV's power
    # (5x NumPy's cube root) is defined.
    t = np.ascontiguousarray(_transform(linear_rgb, _RGB2XYZ / _WHITE[:, None]),
                             dtype=np.float32)
    delta = np.float32(6.0 / 29.0)
    f = np.where(t > delta ** 3, cv2.pow(t, 1.0 / 3.0).reshape(t.shape),
                 t / (3 * delta * delta) + np.float32(4.0 / 29.0))
    L = 116.0 * f[..., 1] - 16.0
    a = 500.0 * (f[..., 0] - f[..., 1])
    b = 200.0 * (f[..., 1] - f[..., 2])
    return np.stack([L, 0.01 * L * a, 0.01 * L * b], axis=-1)


def _hyab(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    d = x - y
    return np.abs(d[..., 0]) + np.hypot(d[..., 1], d[..., 2])


@functools.cache
def _cmax() -> float:
    """The colour difference's scale: the HyAB distance of green to blue, raised to qc."""
    green, blue = _hunt_lab(np.array([0.0, 1.0, 0.0])), _hunt_lab(np.array([0.0, 0.0, 1.0]))
    return float(_hyab(green, blue)) ** _QC


def _csf_radius(ppd: float) -> int:
    return math.ceil(3.0 * math.sqrt(max(_CSF[2][1], _CSF[2][3]) / (2.0 * math.pi ** 2)) * ppd)


def _csf_terms(channel: int, ppd: float) -> list[tuple[float, np.ndarray]]:
    """The channel's filter as ``[(weight, 1-D Gaussian)]``: sum of weight * g ⊗ g."""
    r = _csf_radius(ppd)
    x = np.arange(-r, r + 1) / ppd  # degrees
    a1, b1, a2, b2 = _CSF[channel]
    terms = [(a * math.sqrt(math.pi / b), np.exp(-math.pi ** 2 * x * x / b))
             for a, b in ((a1, b1), (a2, b2)) if a != 0.0]
    # The 2-D kernel is normalised to sum 1; its sum is the sum of the outer products'.
    total = sum(w * g.sum() ** 2 for w, g in terms)
    return [(w / total, g) for w, g in terms]


def _feature_kernels(ppd: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """1-D profiles: edge (first derivative), point (second derivative), and the Gaussian.

    The 2-D kernels are ``profile(x) * gauss(y)`` with positive and negative weights each
    normalised to sum +-1; the sign depends on ``x`` alone, so the normalisation splits
    into the profile's positive and negative parts over the Gaussian's sum.
    """
    sd = 0.5 * _FEATURE_WIDTH * ppd
    r = math.ceil(3.0 * sd)
    x = np.arange(-r, r + 1, dtype=np.float64)
    g = np.exp(-x * x / (2.0 * sd * sd))
    out = []
    for profile in (-x * g, (x * x / (sd * sd) - 1.0) * g):
        pos, neg = profile[profile > 0].sum(), -profile[profile < 0].sum()
        out.append(np.where(profile > 0, profile / pos, profile / neg))
    return out[0], out[1], g / g.sum()


def _filter(image: np.ndarray, kx: np.ndarray, ky: np.ndarray) -> np.ndarray:
    import cv2

    return cv2.sepFilter2D(image, cv2.CV_32F, kx.astype(np.float32), ky.astype(np.float32),
                           borderType=cv2.BORDER_REPLICATE)


def _features(y: np.ndarray, ppd: float) -> tuple[np.ndarray, np.ndarray]:
    edge, point, gauss = _feature_kernels(ppd)
    mags = []
    for k in (edge, point):
        gx, gy = _filter(y, k, gauss), _filter(y, gauss, k)
        mags.append(np.hypot(gx, gy))
    return mags[0], mags[1]


class FlipImage:
    """What ꟻLIP needs of one image: its filtered colours and its features (module notes).

    Parameters
    ----------
    image : ndarray of shape (rows, columns, 3)
        uint8 sRGB.
    ppd : float, default :data:`PPD`
        Pixels per degree of visual angle.

    Attributes
    ----------
    lab : ndarray of shape (rows, columns, 3)
        Hunt-adjusted CIELAB of the filtered image.
    edges, points : ndarray of shape (rows, columns)
        Feature magnitudes of the achromatic channel.
    """

    def __init__(self, image: np.ndarray, ppd: float = PPD):
        self.ppd = float(ppd)
        ycc = _ycxcz(_LINEAR_OF_BYTE[np.asarray(image)])
        filtered = np.empty_like(ycc)
        for c in range(3):
            plane = np.ascontiguousarray(ycc[..., c])
            filtered[..., c] = sum(w * _filter(plane, g, g) for w, g in _csf_terms(c, ppd))
        self.lab = _hunt_lab(np.clip(_ycxcz_to_linear(filtered), 0.0, 1.0))
        self.edges, self.points = _features((ycc[..., 0] + 16.0) / 116.0, ppd)


def ldr_flip_map(reference, test, ppd: float | None = None) -> np.ndarray:
    """The LDR-ꟻLIP error map of ``test`` against ``reference`` (module notes).

    Parameters
    ----------
    reference, test : ndarray of shape (rows, columns, 3) or FlipImage
        uint8 sRGB images, or their :class:`FlipImage` (computed once for many maps).
    ppd : float, optional
        Pixels per degree of visual angle: that of a given :class:`FlipImage`, else
        :data:`PPD`. A value other than a given image's is refused.

    Returns
    -------
    ndarray of shape (rows, columns), float32
        The error per pixel, 0..1.

    Examples
    --------
    >>> black, grey = np.zeros((16, 16, 3), np.uint8), np.full((16, 16, 3), 128, np.uint8)
    >>> float(ldr_flip_map(black, black).max()), round(float(ldr_flip_map(black, grey).mean()), 3)
    (0.0, 0.934)
    """
    given = {x.ppd for x in (reference, test) if isinstance(x, FlipImage)}
    if ppd is not None:
        given.add(float(ppd))
    if len(given) > 1:
        raise InputError(f"ppd: expected one viewing condition, got {sorted(given)} pixels "
                         "per degree (the FlipImage was made for another)")
    ppd = given.pop() if given else PPD
    ref, tst = (x if isinstance(x, FlipImage) else FlipImage(x, ppd) for x in (reference, test))
    colour = _hyab(ref.lab, tst.lab) ** _QC
    cmax = _cmax()
    knee = _PC * cmax
    colour = np.where(colour < knee, colour * (_PT / knee),
                      _PT + (colour - knee) / (cmax - knee) * (1.0 - _PT))
    feature = (np.maximum(np.abs(ref.edges - tst.edges), np.abs(ref.points - tst.points))
               / math.sqrt(2.0)) ** _QF
    return colour ** (1.0 - feature)
