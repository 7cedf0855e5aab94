"""The Kalman tracker (drake_nav.algorithms.tracking): paper Sec. III-A and the additions."""

import dataclasses as dc

import numpy as np
import pytest
from perception_cases import DT, P, R, _walk, run_tracker, standing_then_walking

from drake_nav.algorithms.tracking import TrackState, reacquire, tracker_step
from drake_nav.params import TrackerParams


def _steady_state_std(accel_std: float, dt: float, noise: float) -> tuple[float, float]:
    """Position and velocity std (m, m/s) per axis of the steady-state Kalman filter for the
    white-acceleration constant-velocity model, one axis (F and Q written out by hand), from
    the discrete algebraic Riccati equation of the prior covariance."""
    from scipy.linalg import solve_discrete_are

    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = accel_std**2 * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]])
    H, Rz = np.array([[1.0, 0.0]]), np.array([[noise**2]])
    prior = solve_discrete_are(F.T, H.T, Q, Rz)
    gain = prior @ H.T @ np.linalg.inv(H @ prior @ H.T + Rz)
    post = (np.eye(2) - gain @ H) @ prior
    return float(np.sqrt(post[0, 0])), float(np.sqrt(post[1, 1]))


def test_constant_velocity_target_converges():
    """After 60 scans (4 s) of fixes with 1 cm noise the estimate is within 3 steady-state
    standard deviations of the truth (from the Riccati equation; the walk has no
    acceleration, so the filter's errors are if anything smaller than it assumes), and its
    covariance has come to that steady state."""
    rng = np.random.default_rng(3)
    v = np.array([0.8, -0.3])
    states = run_tracker([[np.array([1.0, 2.0]) + v * k * DT] for k in range(60)], rng)
    last = states[-1]
    assert len(last) == 1 and last.confirmed(P)[0] and last.moving[0]
    sp, sv = _steady_state_std(P.accel_noise_std, DT, 0.01)
    np.testing.assert_allclose(last.x[0, 2:], v, atol=3 * sv)
    np.testing.assert_allclose(last.x[0, :2], np.array([1.0, 2.0]) + v * 59 * DT, atol=3 * sp)
    np.testing.assert_allclose(np.sqrt(np.diag(last.P[0])), [sp, sp, sv, sv], rtol=0.02)


def test_static_target_never_moves():
    rng = np.random.default_rng(4)
    states = run_tracker([[[2.0, 1.0]] for _ in range(300)], rng, noise=0.01)
    assert not any(s.moving.any() for s in states)
    assert len(states[-1]) == 1 and states[-1].ids[0] == 1


def test_crossing_targets_keep_their_ids():
    rng = np.random.default_rng(5)
    frames = []
    for k in range(90):
        t = k * DT
        a = np.array([-2.0 + 1.0 * t, 0.4])  # they pass 0.8 m apart
        b = np.array([4.0 - 1.0 * t, -0.4])
        frames.append([a, b])
    states = run_tracker(frames, rng)
    ids_a, ids_b = set(), set()
    for k, s in enumerate(states[5:], start=5):
        t = k * DT
        a = np.array([-2.0 + t, 0.4])
        for i in range(len(s)):
            (ids_a if np.linalg.norm(s.x[i, :2] - a) < 0.3 else ids_b).add(int(s.ids[i]))
    assert len(ids_a) == 1 and len(ids_b) == 1 and ids_a != ids_b


def test_missed_detections_coast_and_keep_the_id():
    rng = np.random.default_rng(6)
    v = np.array([1.0, 0.0])
    hidden = set(range(30, 44))  # 14 scans, just under a second
    states = run_tracker([[v * k * DT] for k in range(70)], rng, drop=hidden)
    assert all(len(states[k]) == 1 for k in range(31, 44))
    assert states[35].misses[0] == 6  # coasting, covariance growing
    assert states[43].P[0, 0, 0] > states[29].P[0, 0, 0]
    assert states[-1].ids.tolist() == [1]


def test_tentative_tracks_die_and_nan_is_ignored():
    states = run_tracker([[[1.0, 1.0]], [], [], [], [[np.nan, 2.0]], []])
    assert len(states[0]) == 1 and not states[0].confirmed(P)[0]
    assert len(states[3]) == 0  # unconfirmed: deleted after tentative_max_misses
    assert len(states[4]) == 0  # a NaN measurement starts nothing


@pytest.mark.parametrize("speed,kept", [(1.5, True), (4.0, False)])
def test_a_track_faster_than_any_walker_is_deleted(speed, kept):
    """1.5 m/s (a brisk walker) is tracked; 4 m/s (clutter, e.g. a wall beside a spinning
    robot) is deleted once its speed is significant (max_speed 2.5 m/s)."""
    rng = np.random.default_rng(5)
    v = np.array([speed, 0.0])
    states = run_tracker([[np.array([1.0, 2.0]) + v * k * DT] for k in range(45)], rng)
    tracked = [len(s) > 0 and s.confirmed(P).any() for s in states[-15:]]
    assert all(tracked) if kept else not any(tracked)


@pytest.mark.parametrize("speed,lag", [(1.0, 1.0), (1.0, 0.5), (1.0, 0.0), (1.5, 1.0)])
def test_a_standing_person_who_sets_off_keeps_its_track(speed, lag):
    """The same id throughout (no new track to confirm), `moving` within two scans of the
    first fix that shows the step, and the velocity right 0.6 s on: the maneuver step (a
    velocity jump) and the re-acquisition within max_speed of the prediction."""
    for seed in range(8):
        states = run_tracker(standing_then_walking(speed, lag), np.random.default_rng(seed))
        ids = {int(i) for s in states[40:] for i in s.ids}
        assert ids == {1}, (seed, ids)
        shows = 46 if lag > 0 else 47
        assert states[shows + 1].moving[0], seed
        np.testing.assert_allclose(states[46 + 9].x[0, 2:], [0.0, -speed], atol=0.3)


def test_the_maneuver_step_reads_the_speed_not_twice_it():
    """A person setting off at 1.2 m/s: the first moving estimate is within 40% of the
    truth (a white-acceleration maneuver step read about twice the speed)."""
    for seed in range(8):
        states = run_tracker(standing_then_walking(1.2, 1.0), np.random.default_rng(seed))
        first = next((s for s in states[45:] if len(s) == 1 and s.moving[0]), None)
        assert first is not None and first.ids[0] == 1, seed
        assert abs(np.linalg.norm(first.x[0, 2:]) - 1.2) <= 0.4 * 1.2, (seed, first.x[0])


def test_reacquire_pairs_only_within_reach():
    state = TrackState(
        ids=np.array([1, 2]),
        x=np.array([[0.0, 0.0, 0.0, 0.0], [5.0, 0.0, 0.0, 0.0]]),
        P=np.repeat(np.diag([1e-4, 1e-4, 1e-2, 1e-2])[None], 2, 0),
        ages=np.ones(2),
        hits=np.array([10, 10]),
        misses=np.zeros(2, np.int64),
        moving=np.zeros(2, bool),
        t=1.0,
    )
    z = np.array([[0.15, 0.0], [5.4, 0.0]])
    R = np.repeat((np.eye(2) * 0.01**2)[None], 2, 0)
    pairs, lost, new = reacquire(
        state, np.array([0, 1]), np.array([0, 1]), z, R, np.full(2, 0.167)
    )
    assert pairs == [(0, 0)]  # 0.15 m is within 0.167 m + 3 sigma; 0.4 m is not
    assert lost.tolist() == [1] and new.tolist() == [1]
    assert reacquire(state, np.array([], np.int64), np.array([0]), z, R, np.full(2, 1.0))[0] == []


@pytest.mark.parametrize(
    "switches,kept",
    [
        ({}, True),
        ({"maneuver": False}, True),
        ({"reacquire": False}, True),
        ({"maneuver": False, "reacquire": False}, False),
    ],
)
def test_the_track_kept_through_a_set_off_needs_one_of_the_two_additions(switches, kept):
    """A standing person who sets off at 1-1.5 m/s keeps its id with the maneuver step or the
    re-acquisition (each alone suffices here); with both off (the paper's plain filter) the
    step leaves the gate and a new track starts."""
    params = dc.replace(P, **switches)
    for speed, lag in ((1.0, 1.0), (1.5, 1.0)):
        for seed in range(4):
            rng = np.random.default_rng(seed)
            state, ids = TrackState.empty(0.0), set()
            for k, zs in enumerate(standing_then_walking(speed, lag)):
                z = np.array(zs, float) + 0.01 * rng.standard_normal((1, 2))
                state = tracker_step(state, k * DT, z, R[None], params)
                if k >= 40:
                    ids |= {int(i) for i in state.ids}
            assert (ids == {1}) == kept, (switches, speed, seed, ids)


def test_without_the_additions_a_step_is_the_plain_kalman_filter():
    """maneuver and reacquire off: one confirmed track and a fix inside the gate give
    filterpy's KalmanFilter predict/update with the white-acceleration Q written out by hand."""
    from filterpy.kalman import KalmanFilter

    params = dc.replace(P, maneuver=False, reacquire=False)
    x0 = np.array([1.0, 2.0, 0.5, -0.2])
    P0 = np.diag([0.01, 0.01, 0.04, 0.04])
    state = TrackState(
        ids=np.array([1]), x=x0[None], P=P0[None], ages=np.ones(1), hits=np.array([10]),
        misses=np.zeros(1, np.int64), moving=np.ones(1, bool), t=1.0,
    )  # fmt: skip
    dt, z = 0.1, np.array([1.06, 1.97])
    out = tracker_step(state, 1.0 + dt, z[None], R[None], params)
    kf = KalmanFilter(dim_x=4, dim_z=2)
    kf.x, kf.P = x0.copy(), P0.copy()
    kf.F = np.array([[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], float)
    q = params.accel_noise_std**2
    block = q * np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]])
    kf.Q = np.zeros((4, 4))
    kf.Q[np.ix_([0, 2], [0, 2])] = block
    kf.Q[np.ix_([1, 3], [1, 3])] = block
    kf.H, kf.R = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float), R.copy()
    kf.predict()
    kf.update(z)
    assert out.ids.tolist() == [1]
    np.testing.assert_allclose(out.x[0], kf.x, atol=1e-12)
    np.testing.assert_allclose(out.P[0], kf.P, atol=1e-12)


def test_in_view_is_the_lidars_field_of_view_and_range():
    from drake_nav.algorithms.tracking import in_view

    sensor = (0.0, 0.0, 0.0, np.deg2rad(270.0), 10.0)  # at the origin facing +x
    pts = np.array([[2.0, 0.0], [-2.0, 0.0], [0.0, 2.0], [-2.0, -2.1], [9.8, 0.0]])
    # ahead; behind (blind); 90 deg left (in the 270 deg view); 134 deg right but its 0.3 m
    # body reaches into the blind sector; in range only to its centre.
    np.testing.assert_array_equal(in_view(pts, np.full(5, 0.3), sensor), [1, 0, 1, 0, 0])


@pytest.mark.parametrize("coast", [False, True])
def test_a_walker_in_the_blind_sector_coasts_only_with_coast_unseen(coast):
    """A confirmed walker, seen ahead for 10 scans; then the sensor turns round (yaw pi) and
    the walker, walking on along +x, is in its blind sector (no fixes). Without coast_unseen
    the track is a miss every scan and goes after max_misses (15 scans, 1 s); with it, it
    coasts, predicted at its speed and never counted as missed, until its position std
    exceeds unseen_max_std."""
    params = dc.replace(P, coast_unseen=coast)
    state = TrackState.empty(0.0)
    alive = []
    for k in range(150):
        t = k * DT
        p = np.array([1.0 + t, 0.0])
        seen = k < 10
        z = p[None] if seen else np.zeros((0, 2))
        sensor = (0.0, 0.0, 0.0 if seen else np.pi, np.deg2rad(270.0), 10.0)
        state = tracker_step(state, t, z, np.repeat(R[None], len(z), 0), params, sensor=sensor)
        alive.append(len(state) == 1)
        if coast and len(state) and not seen:
            assert state.misses[0] == 0
            np.testing.assert_allclose(state.x[0, :2], p, atol=0.15)
    gone = alive.index(False)
    if coast:
        assert gone > 10 + P.max_misses + 10
    else:
        assert gone == 10 + P.max_misses


def test_a_track_moves_only_on_floor_seen_free():
    """A cluster sliding at 1 m/s over never-seen cells (a block's edge being revealed) is
    not flagged moving; over seen-free floor it is; without the switch, either is."""
    on = TrackerParams(free_space_evidence=True, motion_evidence=2)
    assert _walk(True, on).moving.tolist() == [True]
    assert _walk(False, on).moving.tolist() == [False]
    assert _walk(False, dc.replace(on, free_space_evidence=False)).moving.tolist() == [True]
    assert _walk(True, on).evidence.tolist() == [45]


def _slide_after_evidence(params, n_free=15, n=60):
    """A target at 1 m/s along x whose first ``n_free`` measurements stood on floor seen free
    and the rest on cells no beam passed (a walker's track slid onto a wall); the moving
    flag at every scan."""
    state, flags = TrackState.empty(0.0), []
    for k in range(n):
        z = np.array([[1.0 + k * DT, 2.0]])
        seen = np.array([k < n_free])
        state = tracker_step(state, k * DT, z, R[None], params, seen_free=seen)
        flags.append(bool(state.moving[0]))
    return state, flags


def test_the_evidence_window_drops_the_flag_once_the_evidence_is_that_old():
    """With ``evidence_window`` 1 s the flag holds while the last measurement on seen-free
    floor is at most 1 s old (scan 14 at 14 / 15 s) and drops after (from scan 30: 30 / 15 s
    = 2 s, one period past 14 / 15 + 1 s); without the window evidence once is enough."""
    on = TrackerParams(free_space_evidence=True, motion_evidence=2, evidence_window=1.0)
    state, flags = _slide_after_evidence(on)
    assert state.evidence.tolist() == [15]
    assert state.evidence_t[0] == pytest.approx(14 * DT)
    last = 14 * DT + 1.0
    for k, moving in enumerate(flags):
        if 5 <= k and k * DT <= last + 1e-9:
            assert moving, k
        if k * DT > last + 1e-9:
            assert not moving, k
    _, off = _slide_after_evidence(dc.replace(on, evidence_window=None))
    assert all(off[5:])


def test_the_evidence_window_keeps_a_walker_whose_evidence_keeps_coming():
    on = TrackerParams(free_space_evidence=True, motion_evidence=2, evidence_window=0.5)
    assert _walk(True, on).moving.tolist() == [True]
    assert _walk(True, on).evidence_t[0] == pytest.approx(44 * DT)


def test_the_evidence_window_rejects_an_impossible_value():
    with pytest.raises(ValueError, match="evidence_window"):
        TrackerParams(evidence_window=0.0)


def _walk_away(params, sensor):
    """A target at 1 m/s along x from (1, 2), its measurements never on floor seen free, the
    clusterer naming it vacated every other scan (another track the others)."""
    state = TrackState.empty(0.0)
    for k in range(45):
        z = np.array([[1.0 + k * DT, 2.0]])
        vacated = state.ids.copy() if k % 2 else np.array([99])
        state = tracker_step(
            state,
            k * DT,
            z,
            R[None],
            params,
            sensor=sensor,
            seen_free=np.array([False]),
            vacated=vacated,
        )
    return state


@pytest.mark.parametrize("switch", [True, False])
def test_a_track_whose_cells_the_beams_cross_moves_with_the_vacated_evidence(switch):
    """A target walking away at 1 m/s over never-seen cells (its own body hid the floor), whose
    earlier cells the beams cross each scan (the clusterer's ``vacated``): moving with
    ``vacated_evidence``, not without; a scan that names another track counts for nothing."""
    params = TrackerParams(free_space_evidence=True, motion_evidence=2, vacated_evidence=switch)
    state = _walk_away(params, (0.0, 2.0, 0.0, np.deg2rad(270.0), 10.0))  # behind it on its line
    assert state.moving.tolist() == [switch]
    assert state.evidence.tolist() == ([22] if switch else [0])


def test_the_vacated_evidence_counts_only_for_a_track_going_away_along_the_line_of_sight():
    """The same target seen from beside its way (its velocity across the line of sight, where
    floor seen free shows a walker) gets none of it."""
    params = TrackerParams(free_space_evidence=True, motion_evidence=2, vacated_evidence=True)
    state = _walk_away(params, (2.0, -2.0, np.pi / 2, np.deg2rad(270.0), 10.0))
    assert state.evidence.tolist() == [0] and state.moving.tolist() == [False]


def test_occluded_means_every_beam_across_the_person_returned_short():
    from drake_nav.algorithms.tracking import occluded

    angles = np.linspace(-np.pi / 2, np.pi / 2, 181)
    ranges = np.full(181, np.inf)
    ranges[80:101] = 2.0  # a block 2 m ahead, about +-10 degrees
    people = np.array([[4.0, 0.0], [1.5, 0.0], [4.0, 2.5], [4.0, 0.6]])
    got = occluded(people, np.full(4, 0.3), (0.0, 0.0, 0.0), angles, ranges)
    # Behind the block; in front of it; off to the side (free beams); half behind its edge.
    assert got.tolist() == [True, False, False, False]
    assert not occluded(people[:1], [0.3], (0.0, 0.0, 0.0), angles, np.full(181, np.nan))[0]


def test_a_confirmed_track_coasts_while_hidden_and_is_missed_when_not():
    """A walker passes behind a block for 2 s (30 scans, twice max_misses): with
    coast_occluded its track lives on (position std growing) and takes the walker back; without
    it the track is deleted and the walker comes back under a new id."""
    angles = np.linspace(-np.pi, np.pi, 721)
    blocked = np.full(721, np.inf)
    blocked[np.abs(angles) < np.deg2rad(25)] = 1.0  # a block 1 m ahead of the sensor at 0
    sensor = (0.0, 0.0, 0.0, 2 * np.pi, 10.0)

    def run(params):
        state, ids, stds = TrackState.empty(0.0), [], []
        for k in range(90):
            t = k * DT
            y = -2.0 + 1.0 * t  # walks +y at x = 3 m, behind the block for |y| < 1.4
            hidden = abs(y) < 1.4
            z = np.zeros((0, 2)) if hidden else np.array([[3.0, y]])
            scan = (angles, blocked)
            state = tracker_step(state, t, z, np.repeat(R[None], len(z), 0), params,
                                 sensor=sensor, scan=scan)  # fmt: skip
            if len(state):
                ids.append(int(state.ids[0]))
                stds.append(float(np.sqrt(state.P[0, 0, 0])))
        return state, ids, stds

    on = TrackerParams(coast_occluded=True, coast_unseen=False)
    state, ids, stds = run(on)
    assert set(ids) == {1} and len(state) == 1 and state.moving[0]
    assert max(stds) > 5 * stds[0]  # it grew while hidden
    state, ids, _ = run(dc.replace(on, coast_occluded=False))
    assert len(set(ids)) >= 2  # deleted behind the block; the walker came back as new
