"""`Scenario.robust`: the robust law of docs/robust-law.md, the same controller on every surface,
its fields settable as on any scenario, and its headline figures (pinned; the document's tables
come from contact_rs.design, whose evaluation these tests reuse)."""

from __future__ import annotations

import math
import struct
from pathlib import Path

import contact_rs as cr
import numpy as np
import pytest
from contact_rs.design import (
    candidates,
    constraints,
    laws,
    montecarlo,
    search,
    stability_map,
    sweeps,
    timing,
)

SURFACES = ("sponge", "cardboard", "steel")
CONTROLLER = (
    "g_f",
    "g_a",
    "g_v",
    "g_p",
    "feedback",
    "topology",
    "post_contact_gain",
    "settle_dwell",
    "settle_band",
    "settle_min_time",
    "impact_duration",
    "impact_gain",
    "impact_threshold",
    "impact_release",
    "gain_window",
    "loop_gain",
    "loop_momentum",
    "stopped_gain",
    "command_min",
    "command_max",
)
# Headline figures of docs/robust-law.md: the map scored on both counts of bounces (neither
# the samples nor the plant's truth between them sees one), and the points where only the truth
# sees a bounce (the tip left and returned between two samples).
MAP_SETTLED_WITHOUT_BOUNCE = 95
EQ24_MAP_SETTLED_WITHOUT_BOUNCE = 38
MAP_BOUNCED_BETWEEN_SAMPLES_ONLY = 24
EQ24_MAP_BOUNCED_BETWEEN_SAMPLES_ONLY = 13
MC_STEEL_SETTLED_WITHOUT_BOUNCE = 200
MC_STEEL_MEETING_EVERY_LIMIT = 200


def test_one_controller_on_every_surface() -> None:
    steel = cr.Scenario.robust("steel")
    for env in SURFACES:
        s = cr.Scenario.robust(env)
        for f in CONTROLLER:
            assert getattr(s, f) == getattr(steel, f), (env, f)
        # Everything but the controller is the paper's run on that surface.
        paper = cr.Scenario.paper(env, "accel_velocity").to_dict()
        diff = {k for k, v in s.to_dict().items() if paper[k] != v}
        assert diff <= set(CONTROLLER), diff
        assert s.environment == env
    assert steel.feedback == "accel_velocity" and steel.topology == "parallel"
    assert cr.Scenario.paper("steel", "accel_velocity").post_contact_gain == 1.0
    assert steel.post_contact_gain < 1.0


def test_fields_are_settable_and_round_trip() -> None:
    s = cr.Scenario.robust(
        "steel", duration=1.5, pulse_start=1.0, pulse_duration=0.05, pulse_amplitude=2.9
    )
    assert (s.duration, s.pulse_start, s.pulse_duration, s.pulse_amplitude) == (1.5, 1.0, 0.05, 2.9)
    s.seed = 7
    s.post_contact_gain = 0.5
    back = eval(repr(s), {"Scenario": cr.Scenario})  # noqa: S307 - repr is documented to evaluate back
    assert back == s
    assert cr.Scenario.from_dict(s.to_dict()) == s


def test_errors_name_the_field() -> None:
    with pytest.raises(cr.UnknownNameError):
        cr.Scenario.robust("wood")
    with pytest.raises(cr.NotPositiveError) as e:
        cr.Scenario.robust("steel", post_contact_gain=0.0).validate()
    assert e.value.field == "post_contact_gain"


def test_the_paper_surfaces_settle_without_a_bounce() -> None:
    res = cr.sweep(cr.Scenario.robust("steel"), {"environment": list(SURFACES)})
    c = res.columns
    assert list(c["verdict"]) == ["settled"] * 3
    assert list(c["bounces"]) == [0, 0, 0]
    assert np.all(c["settling_time"] <= 0.150 + 1e-9), c["settling_time"]


def test_the_pulse_is_halved_against_velocity_feedback() -> None:
    for env in constraints.PULSE_SURFACES:
        robust = cr.simulate(constraints.with_pulse(cr.Scenario.robust(env)))
        velocity = cr.simulate(constraints.with_pulse(cr.Scenario.paper(env, "velocity")))
        assert constraints.pulse_deviation(robust) <= 0.5 * constraints.pulse_deviation(velocity), (
            env
        )


def test_every_constraint_holds_on_the_nominal_rig() -> None:
    ref = constraints.velocity_reference()
    s = cr.Scenario.robust("steel")
    figs = constraints.evaluate_constraints(s, sweeps.one(s))[0]
    assert figs.failed(ref) == []
    assert figs.violation(ref) == 0.0


def test_the_monte_carlo_headline_on_steel() -> None:
    # The draws of docs/robust-law.md's Monte Carlo table on steel (seed 2002, noise on).
    draws = montecarlo.mc_draws("steel", montecarlo.SEED + 2)
    assert len(draws) == 200
    figs = [montecarlo.draw_figures_of_merit(d) for d in draws]
    ok = sum(f.verdict["steel"] == "settled" and f.bounces["steel"] == 0 for f in figs)
    assert ok == MC_STEEL_SETTLED_WITHOUT_BOUNCE
    # On the plant's own count too, and every limit in as many draws as the document says.
    assert sum(f.bounce_free("steel") for f in figs) == MC_STEEL_SETTLED_WITHOUT_BOUNCE
    ref = constraints.velocity_reference()
    assert sum(f.meets("steel", ref) for f in figs) == MC_STEEL_MEETING_EVERY_LIMIT


def test_the_map_headline_and_stable_linear_loops() -> None:
    confs = laws.configurations()
    points = stability_map.map_points(confs["robust"])
    assert len(points) == 153
    robust = stability_map.evaluate_map(confs["robust"], sweeps.one(confs["robust"]), points)
    eq24 = stability_map.evaluate_map(confs["eq. (24)"], sweeps.one(confs["eq. (24)"]), points)
    assert int(robust.score[0]) == MAP_SETTLED_WITHOUT_BOUNCE
    assert int(eq24.score[0]) == EQ24_MAP_SETTLED_WITHOUT_BOUNCE
    for m, between in (
        (robust, MAP_BOUNCED_BETWEEN_SAMPLES_ONLY),
        (eq24, EQ24_MAP_BOUNCED_BETWEEN_SAMPLES_ONLY),
    ):
        assert m.truth_bounces is not None
        assert int(((m.bounces[0] == 0) & (m.truth_bounces[0] > 0)).sum()) == between
        # A bounce the samples see is a contact the plant lost.
        assert not ((m.bounces[0] > 0) & (m.truth_bounces[0] == 0)).any()
    assert (robust.radius < 1.0).all()


def test_spectral_radius_matches_stability() -> None:
    s = cr.Scenario.robust("steel")
    r = cr.spectral_radius(s, "force")
    assert r is not None and 0.0 < r < 1.0
    # The paper's 200 Hz accelerometer destabilises eq. (24) on steel (docs/reproduction.md).
    bad = cr.Scenario.paper("steel", "accel_velocity", accelerometer_bandwidth_hz=200.0)
    rb = cr.spectral_radius(bad, "force")
    assert rb is not None and rb > 1.0


def test_spectral_radius_is_continuous_across_ulps_of_damping() -> None:
    # The robust force loop at the map's 5.6e5 N/m, zeta 0.31 point: an unbalanced QR iteration
    # reported radii of 1.2 to 2.5 at about one b_e in four here, for a loop whose radius is
    # 0.96650250600882 (LAPACK's dgeev on the same state matrix).
    k_e = struct.unpack("<d", struct.pack("<Q", 0x4121294AA67F5974))[0]
    b_e = struct.unpack("<d", struct.pack("<Q", 0x40509101C3B3AEF0))[0]
    s = cr.Scenario.robust("steel").replace(k_e=k_e, b_e=b_e)
    for _ in range(40):
        r = cr.spectral_radius(s.replace(b_e=b_e), "force")
        assert r is not None and abs(r - 0.96650250600882) < 1e-9, (b_e, r)
        b_e = math.nextafter(b_e, math.inf)


def test_a_robust_run_replays_from_its_recording(tmp_path: Path) -> None:
    s = cr.Scenario.robust("steel", duration=0.3)
    recorded = cr.simulate(s, record=tmp_path / "robust.mcap")
    back = cr.read_run(tmp_path / "robust.mcap")
    assert back.scenario == s
    assert back.scenario.post_contact_gain == s.post_contact_gain
    assert cr.simulate(back.scenario).force.tobytes() == recorded.force.tobytes()


def test_the_selection_ranks_constraints_then_bounces_then_timing_then_map() -> None:
    c = candidates.ANCHOR

    def scored(
        violation: float,
        ok: tuple[int, int, int],
        score: int,
        stable: bool = True,
        timely: tuple[int, int, int] = (0, 0, 0),
        timing_slack: float = 0.0,
    ):
        return search.Scored(c, violation, 0.0, ok, timely, 24, score, stable, timing_slack)

    robust = scored(0.0, (24, 24, 23), 70)
    fragile = scored(0.0, (24, 24, 12), 90, timely=(24, 24, 12))
    infeasible = scored(0.1, (24, 24, 24), 100, timely=(24, 24, 24))
    unstable = scored(0.0, (24, 24, 24), 100, stable=False, timely=(24, 24, 24))
    # 23/24 reaches the 95 % asked, so among such laws the timing, then the margin, then the
    # map decide.
    better_map = scored(0.0, (24, 23, 24), 75)
    with_margin = scored(0.0, (24, 23, 24), 60, timing_slack=0.2)
    timely = scored(0.0, (24, 23, 24), 50, timely=(1, 10, 10))
    ranked = sorted(
        [fragile, infeasible, unstable, robust, better_map, with_margin, timely],
        key=search.Scored.key,
        reverse=True,
    )
    assert ranked == [timely, with_margin, better_map, robust, fragile, infeasible, unstable]
    # A bounce-free draw more on the worst surface outranks any timing.
    assert search.Scored.key(scored(0.0, (24, 24, 24), 40)) > search.Scored.key(timely)
    # The timing is the least count over the hard surfaces: the sponge's count does not rank,
    # and a draw more on the worse of cardboard and steel outranks many on the better.
    sponge = scored(0.0, (24, 24, 24), 50, timely=(20, 10, 10))
    steel = scored(0.0, (24, 24, 24), 50, timely=(1, 10, 10))
    assert search.Scored.key(steel) == search.Scored.key(sponge)
    both = scored(0.0, (24, 24, 24), 50, timely=(0, 11, 11))
    one = scored(0.0, (24, 24, 24), 50, timely=(0, 10, 24))
    assert search.Scored.key(both) > search.Scored.key(one)


def test_a_draw_meets_every_limit_only_in_time() -> None:
    ref = constraints.velocity_reference()
    s = cr.Scenario.robust("steel")
    f = constraints.evaluate_constraints(s, sweeps.one(s))[0]
    assert all(f.meets(e, ref) for e in constraints.SURFACES)
    assert f.timing_slack() == pytest.approx(
        min(
            [1 - f.settle[e] / constraints.SETTLE_MAX for e in constraints.SURFACES]
            + [1 - f.post[e] / constraints.POST_MAX for e in constraints.SURFACES]
        )
    )
    f.post["steel"] = constraints.POST_MAX + 1e-3
    assert not f.meets("steel", ref) and f.meets("cardboard", ref)
    f.post["steel"], f.pulse["steel"] = 0.05, 10.0
    assert not f.meets("steel", ref)
    f.pulse["steel"], f.settle["sponge"] = 0.0, constraints.SETTLE_MAX + 1e-3
    assert f.meets("steel", ref) and not f.meets("sponge", ref)
    assert f.timing_slack() < 0


def test_the_spread_of_the_force_loop_gain_is_the_product_of_two_uniform_factors() -> None:
    lo, hi = 1 - montecarlo.MC_SPREAD, 1 + montecarlo.MC_SPREAD
    assert timing.spread_above(lo * lo) == pytest.approx(1.0)
    assert timing.spread_above(hi * hi) == pytest.approx(0.0, abs=1e-9)
    rng = np.random.default_rng(7)
    p = rng.uniform(lo, hi, 200_000) * rng.uniform(lo, hi, 200_000)
    for q in (0.6, 0.95, 1.0, 1.3):
        assert timing.spread_above(q) == pytest.approx(float((p >= q).mean()), abs=5e-3)
    nominal = cr.Scenario.robust("steel")
    draw = nominal.replace(
        amplifier_gain=nominal.amplifier_gain * 0.8, force_gain=nominal.force_gain * 1.25
    )
    assert timing.loop_factor(draw, nominal) == pytest.approx(1.0)


def test_a_bounce_costs_more_the_longer_the_tip_is_off() -> None:
    ref = constraints.velocity_reference()
    s = cr.Scenario.robust("steel")
    f = constraints.evaluate_constraints(s, sweeps.one(s))[0]
    f.bounces["steel"], f.time_out["steel"] = 1, 0.002
    short = f.violation(ref)
    f.time_out["steel"] = 0.004
    assert 1.0 < short < f.violation(ref)
    assert f.slack(ref) == -1.0


def test_the_stopped_gain_speeds_the_hard_surfaces_and_leaves_the_sponge() -> None:
    # The transition's G_f takes the stopped gain only where the estimate's window saw the tip
    # stop: not on the sponge, which is still yielding 20 ms after contact (its run is the same
    # bit for bit without it), and on cardboard and steel, which switch sooner with it.
    s = cr.Scenario.robust("steel")
    assert s.gain_window > 0 and s.stopped_gain > 1.0
    for env in SURFACES:
        with_gain = cr.simulate(cr.Scenario.robust(env))
        without = cr.simulate(cr.Scenario.robust(env, stopped_gain=1.0))
        if env == "sponge":
            assert with_gain.force.tobytes() == without.force.tobytes()
        else:
            assert constraints.post_time(with_gain) < constraints.post_time(without) - 0.01, env


def test_the_estimate_nominals_are_the_presets() -> None:
    s = cr.Scenario.robust("steel")
    assert candidates.estimate_nominals(s) == {
        "loop_gain": s.loop_gain,
        "loop_momentum": s.loop_momentum,
    }
    assert s.loop_gain == pytest.approx(15.0 / 48.0)


def test_the_linear_loops_include_the_stopped_gain() -> None:
    s = cr.Scenario.robust("steel")
    views = stability_map.views(s)
    assert views[1].g_f[0][0] == pytest.approx(s.g_f[0][0] * s.stopped_gain)
    assert stability_map.stopped_view(s.replace(gain_window=0.0)) == s.replace(gain_window=0.0)
    assert stability_map.worst_radius(s) < 1.0


def test_a_bounce_between_samples_counts_in_the_monte_carlo() -> None:
    ref = constraints.velocity_reference()
    s = cr.Scenario.robust("steel")
    f = constraints.evaluate_constraints(s, sweeps.one(s))[0]
    assert f.bounce_free("steel") and f.meets("steel", ref)
    f.truth["steel"] = 1
    assert f.bounces["steel"] == 0 and f.lost("steel") == 1
    assert not f.bounce_free("steel") and not f.meets("steel", ref)
    assert f.violation(ref) >= 1.0
