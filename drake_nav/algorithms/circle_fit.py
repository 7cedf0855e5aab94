"""A person's centre from the near-side arc of their returns: a weighted Gauss-Newton circle fit
with a radius prior, and the covariance of that fit (the tracker's measurement and R). Pure numpy.
"""

import dataclasses as dc

import numpy as np

__all__ = ["GRAZING_FLOOR", "CircleFit", "fit_circle", "fit_circles"]


@dc.dataclass(frozen=True)
class CircleFit:
    """A person's centre from the visible arc of a circle."""

    center: np.ndarray  # (2,) m
    radius: float  # m
    cov: np.ndarray  # (2, 2) m^2, covariance of the centre
    rms: float  # m, RMS of the radial residuals
    radius_meas: float = float("nan")  # m, this arc's own radius estimate (prior removed)
    radius_meas_var: float = float("inf")  # m^2, its variance (inf: the arc tells nothing)


#: Floor on |cos(beam, circle normal)| in the circle fit's noise model.
GRAZING_FLOOR = 0.3


def _centre_guess(points: np.ndarray, sensor: np.ndarray, radius: float) -> np.ndarray:
    """The centroid pushed away from the sensor by 2r/pi (a half arc's centroid offset)."""
    centroid = points.mean(axis=0)
    view = centroid - sensor
    dist = np.linalg.norm(view)
    u = view / dist if dist > 1e-9 else np.array([1.0, 0.0])
    return centroid + (2.0 / np.pi) * radius * u


def fit_circle(
    points: np.ndarray,
    sensor: np.ndarray,
    radius_prior: float,
    radius_std: float,
    noise_std: float,
    floor_std: float,
    iterations: int = 8,
    known_radius: tuple[float, float] | None = None,
    initial_center: np.ndarray | None = None,
) -> CircleFit:
    """Fit a circle to the visible arc of a person; the centre is the measurement.

    The lidar sees only the near side of a person: the centroid of the arc sits short of the
    centre (by about 0.19 m for a 0.3 m cylinder seen across its width), so the centre is
    fitted. Gauss-Newton on the radial residuals ``|p_i - c| - r`` with a Gaussian prior on the
    radius (``radius_prior`` +- ``radius_std``), started from the centroid pushed away from the
    sensor by ``2 r / pi`` (or from ``initial_center``). Range noise moves a return along its
    beam, so each residual's noise is ``noise_std * |cos(beam, normal)|`` (floored at
    GRAZING_FLOOR where the beam grazes the circle).

    The covariance of the centre is ``s^2 (J^T W J + prior)^-1`` marginalised to the centre,
    with ``s`` the larger of ``noise_std`` and the fit's RMS residual (in range-noise units),
    plus ``floor_std^2`` on each axis for the model error (people are not cylinders).

    The arc's own information on the radius (the fit with the population prior removed) is
    returned as ``radius_meas`` +- ``radius_meas_var`` for the tracker, which learns each
    person's radius; ``known_radius`` = (mean, variance) from that track then conditions the
    centre (a Gaussian update of the joint centre-radius estimate), shrinking its uncertainty
    along the line of sight. :func:`fit_circles` does the same for many arcs at once.

    Args:
        points: (K, 2) the cluster's world points (K >= 1).
        sensor: (2,) the sensor's world position.
        radius_prior, radius_std: m, population prior on a person's radius.
        noise_std: m, range noise of the lidar.
        floor_std: m, floor on the centre's standard deviation per axis.
        iterations: Gauss-Newton iterations.
        known_radius: (m, m^2) the track's radius estimate, or None.
        initial_center: (2,) m, a starting guess (the track's prediction), or None.
    """
    return fit_circles(
        [points],
        sensor,
        radius_prior,
        radius_std,
        noise_std,
        floor_std,
        iterations,
        [known_radius],
        [initial_center],
    )[0]


def fit_circles(
    point_sets: list[np.ndarray],
    sensor: np.ndarray,
    radius_prior: float,
    radius_std: float,
    noise_std: float,
    floor_std: float,
    iterations: int = 8,
    known_radii: list | None = None,
    initial_centers: list | None = None,
) -> list[CircleFit]:
    """:func:`fit_circle` for many arcs at once (vectorised over arcs; same results)."""
    n = len(point_sets)
    if n == 0:
        return []
    sensor = np.asarray(sensor, float)
    known_radii = known_radii or [None] * n
    initial_centers = initial_centers or [None] * n
    kmax = max(len(p) for p in point_sets)
    P = np.zeros((n, kmax, 2))
    M = np.zeros((n, kmax))
    for i, pts in enumerate(point_sets):
        P[i, : len(pts)] = pts
        M[i, : len(pts)] = 1.0
    counts = M.sum(axis=1)
    c = np.empty((n, 2))
    r = np.empty(n)
    for i, pts in enumerate(point_sets):
        c[i] = (
            _centre_guess(np.asarray(pts, float), sensor, radius_prior)
            if initial_centers[i] is None
            else initial_centers[i]
        )
        r[i] = radius_prior if known_radii[i] is None else known_radii[i][0]
    w_prior = (noise_std / radius_std) ** 2  # the prior as a pseudo-residual weight
    rays = P - sensor
    rays /= np.maximum(np.linalg.norm(rays, axis=2), 1e-9)[..., None]
    H = np.tile(np.eye(3), (n, 1, 1))
    for _ in range(iterations):
        diff = P - c[:, None, :]
        norm = np.maximum(np.linalg.norm(diff, axis=2), 1e-9)
        res = (norm - r[:, None]) * M
        J = np.stack([-diff[..., 0] / norm, -diff[..., 1] / norm, -np.ones_like(norm)], -1)
        proj = np.maximum(np.abs(np.sum(rays * diff, axis=2) / norm), GRAZING_FLOOR)
        w = M / proj**2
        Jw = J * w[..., None]
        H = np.einsum("nki,nkj->nij", Jw, J)
        H[:, 2, 2] += w_prior
        g = np.einsum("nki,nk->ni", Jw, res)
        g[:, 2] += w_prior * (r - radius_prior)
        step = np.linalg.solve(H + 1e-9 * np.eye(3), -g[..., None])[..., 0]
        c = c + step[:, :2]
        r = np.clip(r + step[:, 2], 0.3 * radius_prior, 2.0 * radius_prior)
        if np.max(np.abs(step)) < 1e-5:  # 10 um: far below the noise
            break
    diff = P - c[:, None, :]
    norm = np.maximum(np.linalg.norm(diff, axis=2), 1e-9)
    proj = np.maximum(np.abs(np.sum(rays * diff, axis=2) / norm), GRAZING_FLOOR)
    rms = np.sqrt(np.sum((((norm - r[:, None]) / proj) ** 2) * M, axis=1) / counts)
    s2 = np.maximum(noise_std, rms) ** 2
    cov3s = s2[:, None, None] * np.linalg.inv(H + 1e-12 * np.eye(3))
    fits = []
    for i in range(n):
        cov3 = cov3s[i]
        theta = np.array([c[i, 0], c[i, 1], r[i]])
        # The arc's own radius information: the posterior's minus the population prior's.
        prior_var = radius_std**2 * s2[i] / noise_std**2
        info = 1.0 / cov3[2, 2] - 1.0 / prior_var
        r_meas, r_meas_var = float("nan"), float("inf")
        if info > 1e-9:
            r_meas_var = 1.0 / info
            r_meas = r_meas_var * (r[i] / cov3[2, 2] - radius_prior / prior_var)
        known = known_radii[i]
        if known is not None and np.isfinite(known[1]):
            gain = cov3[:, 2] / (cov3[2, 2] + known[1])
            theta = theta + gain * (known[0] - theta[2])
            cov3 = cov3 - np.outer(gain, cov3[2, :])
        cov = cov3[:2, :2]
        cov = 0.5 * (cov + cov.T) + floor_std**2 * np.eye(2)
        fits.append(
            CircleFit(
                center=theta[:2],
                radius=float(theta[2]),
                cov=cov,
                rms=float(rms[i]),
                radius_meas=float(r_meas),
                radius_meas_var=float(r_meas_var),
            )
        )
    return fits
