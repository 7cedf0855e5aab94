"""Parameter dataclasses: the paper's defaults and their validation."""

import math

import pytest

from drake_nav.params import (
    ClustererParams,
    GVOParams,
    LidarParams,
    Params,
    PlannerParams,
    PlatformParams,
)
from drake_nav.validation import ConfigError


def test_paper_defaults():
    p = Params()
    assert p.platform.v_max == 1.6  # Table I
    assert p.platform.w_max == pytest.approx(math.pi)  # Table I
    assert p.lidar.fov_deg == 270.0 and p.lidar.rate_hz == 15.0  # Table I
    assert (p.lidar.range_min, p.lidar.range_max) == (0.05, 10.0)  # Table I
    assert p.lidar.num_beams == 811 and p.lidar.resolution_deg == pytest.approx(0.3333, 1e-3)
    assert p.planner.density == 8.0 and p.planner.max_edge == 0.6  # Fig. 3


@pytest.mark.parametrize(
    "factory,field,value,reason",
    [
        (lambda: PlatformParams(v_max=-1.0), "PlatformParams.v_max", "-1.0", "must be > 0"),
        (lambda: PlatformParams(v_min=0.5), "PlatformParams.v_min", "0.5", "must be <= 0"),
        (lambda: PlatformParams(w_max=math.nan), "PlatformParams.w_max", "nan", "finite"),
        (
            lambda: PlatformParams(wheel_separation=0.5),
            "PlatformParams.wheel_separation",
            "0.5",
            "2 \\* robot_radius",
        ),
        (lambda: LidarParams(range_min=20.0), "LidarParams.range_min", "20.0", "range_max"),
        (lambda: LidarParams(fov_deg=400.0), "LidarParams.fov_deg", "400.0", "<= 360"),
        (lambda: ClustererParams(min_samples=0), "ClustererParams.min_samples", "0", ">= 1"),
        (lambda: GVOParams(t_c_th=2.0, t_d_th=1.0), "GVOParams.t_c_th", "2.0", "t_d_th"),
        (lambda: GVOParams(p_th=1.5), "GVOParams.p_th", "1.5", "< 1"),
        (
            lambda: PlannerParams(first_density=20.0),
            "PlannerParams.first_density",
            "20.0",
            "density",
        ),
    ],
)
def test_invalid_parameters_name_field_and_value(factory, field, value, reason):
    with pytest.raises(ConfigError, match=rf"^{field} = {value}: .*{reason}"):
        factory()
