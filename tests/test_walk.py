"""Walking task (biped_envs/HOAP3Walk-v0, TEOWalk-v0) and the zmp-preview baseline.

Fast tier: bad-input errors at construction, the observation layout against the info and the sensors,
the HOAP-3 FSR ZMP against the contact-wrench ZMP, the reference tables against the gait package.
Slow tier: closed-loop walks with zmp-preview (the thesis's 12 HOAP-3 steps, other plans a user would try,
TEO 10 steps of 0.15 m): no fall, every step done, the measured ZMP inside the current support polygon in
every single-support sample (TEO: all but a lift-off sample, on the sole edge); TEO falls without the servo
feed-forward.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import pytest

import biped_envs  # noqa: F401  (registers the ids)
from agents.evaluate import evaluate
from agents.registry import make_policy
from biped_envs.gait.footsteps import plan_footsteps
from biped_envs.gait.phases import SINGLE_LEFT, SINGLE_RIGHT, support_phase

HOAP3 = "biped_envs/HOAP3Walk-v0"
TEO = "biped_envs/TEOWalk-v0"


@pytest.fixture(scope="module")
def hoap3_env():
    env = gym.make(HOAP3)
    yield env
    env.close()


# ------------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize("kwargs, match", [
    ({"steps": 0}, "plan is empty"),
    ({"steps": 1.5}, "integer"),
    ({"step_length": 0.30}, "reach"),
    ({"step_width": 0.05}, "overlaps"),
    ({"lateral": 0.2}, "reach"),
    ({"preview_time": 0.004}, "control period"),
    ({"com_height": 0.0}, "com_height"),
    ({"com_height": -0.1}, "com_height"),
    ({"com_height": 0.35}, "reach"),
    ({"torso": "soft"}, "torso"),
    ({"velocity": 0.05, "step_length": 0.05}, "not both"),
    ({"stride": 0.1}, "stride"),
    ({"servo_interpolation": "cubic"}, "servo_interpolation='cubic'.*'hold', 'linear'"),
    ({"torque_scale": 0.0}, "torque_scale=0.0 must be > 0"),
    ({"torque_scale": "high"}, "torque_scale='high' must be a real number"),
])
def test_bad_input_is_rejected_at_construction(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        gym.make(HOAP3, **kwargs)


def test_servo_interpolation_in_the_config_is_checked(tmp_path):
    from pathlib import Path
    cfg = tmp_path / "walk.yaml"
    own = (Path(__file__).resolve().parents[1] / "configs" / "envs" / "hoap3_walk.yaml").read_text()
    cfg.write_text(own.replace("servo_interpolation: hold", "servo_interpolation: spline"))
    with pytest.raises(Exception, match="servo_interpolation='spline'.*'hold', 'linear'"):
        gym.make(HOAP3, config=str(cfg))


def test_setting_kwargs_are_config_overrides_checked_once(tmp_path):
    """A setting kwarg is an override of the config (WalkSettings checks it, as the same key in the file): the
    same message for both, a wrong type a TypeError; numpy integers pass; episode_seconds and velocity are
    settings too."""
    from pathlib import Path
    from biped_envs.config import ConfigError
    from biped_envs.tasks.walk import SETTING_KWARGS, WalkSettings

    fields = {f.split(".")[0] for f in SETTING_KWARGS.values()}
    assert fields <= set(WalkSettings.__dataclass_fields__)
    cfg = tmp_path / "walk.yaml"
    own = (Path(__file__).resolve().parents[1] / "configs" / "envs" / "hoap3_walk.yaml").read_text()
    cfg.write_text(own.replace("com_height: 0.27", "com_height: -0.1"))
    with pytest.raises(ConfigError, match=r"walk\.yaml: com_height=-0\.1 must be > 0"):
        gym.make(HOAP3, config=str(cfg))
    with pytest.raises(ConfigError, match=r"hoap3_walk\.yaml: com_height=-0\.1 must be > 0"):
        gym.make(HOAP3, com_height=-0.1)
    with pytest.raises(TypeError, match=r"com_height='low' must be a real number"):
        gym.make(HOAP3, com_height="low")
    env = gym.make(HOAP3, steps=np.int64(4), episode_seconds=3.0)
    task = env.unwrapped.task
    assert task.settings.steps == 4 and type(task.settings.steps) is int
    assert task.max_steps == round(3.0 / task.dt)
    env.close()


def test_torque_scale_kwarg_scales_every_torque_limit():
    """The env kwarg overrides the config's torque_scale: every actuator's force range scales with it."""
    base = gym.make(HOAP3).unwrapped.task.model
    raised = gym.make(HOAP3, torque_scale=2.5).unwrapped.task.model
    limited = base.actuator_forcelimited.astype(bool)
    assert limited.any()
    assert np.allclose(raised.actuator_forcerange[limited], 2.5 * base.actuator_forcerange[limited], rtol=1e-12)


def test_too_straight_knees_are_rejected():
    # 0.30 m is below the straight-leg CoM height (0.302 m) but leaves no knee bend for 8 cm steps
    with pytest.raises(ValueError, match="knee|reach"):
        gym.make(HOAP3, com_height=0.30)


# ------------------------------------------------------------------------------------------- layout
def test_obs_layout_is_contiguous_and_matches_the_sensors(hoap3_env):
    task = hoap3_env.unwrapped.task
    layout = task.obs_layout
    assert next(iter(layout.values())).start == 0
    ends = [s.stop for s in layout.values()]
    starts = [s.start for s in layout.values()]
    assert starts[1:] == ends[:-1] and ends[-1] == task.observation_space.shape[0]
    obs, _ = hoap3_env.reset(seed=3)
    # joints: the start stance within the reset noise
    noise = math.radians(task.settings.reset_noise_deg)
    assert np.all(np.abs(obs[layout["q"]] - task.start_qpos[task._leg_qadr]) <= noise + 1e-12)
    assert obs[layout["phase"]].tolist() == [1.0, 0.0, 0.0, 0.0]
    # references in the heading frame: the soles sit one pelvis height below the pelvis
    feet = obs[layout["feet_reference"]]
    h = obs[layout["pelvis_height"]][0]
    assert feet[2] == pytest.approx(-h, abs=2e-3) and feet[5] == pytest.approx(-h, abs=2e-3)
    assert feet[1] == pytest.approx(-0.5 * task.settings.step_width, abs=2e-3)
    # the next two footsteps are the plan's first two swing targets (x ahead by one and two step lengths)
    nxt = obs[layout["next_footsteps"]].reshape(2, 3)
    assert nxt[1, 0] - nxt[0, 0] == pytest.approx(task.settings.step_length, abs=1e-9)


def test_info_reference_follows_the_pattern_generator(hoap3_env):
    """The task's per-step reference is the gait package's pattern at t = k dt; its phase is the plan's."""
    task = hoap3_env.unwrapped.task
    hoap3_env.reset(seed=0)
    for k in range(1, 6):
        _, _, _, _, info = hoap3_env.step(task.nominal_action.astype(np.float32))
        np.testing.assert_array_equal(info["com_reference"], task.pattern["com"][k])
    t = np.arange(task.n_ticks) * task.dt
    phase, step, _ = support_phase(task.plan, t)
    np.testing.assert_array_equal(task.ref_phase, phase)
    np.testing.assert_array_equal(task.ref_step, step)
    # a second plan built directly from the config's numbers gives the same footsteps
    s = task.settings
    plan = plan_footsteps(s.steps, s.step_length, s.step_width, single_support=s.single_support,
                          double_support=s.double_support, initial_hold=max(s.initial_hold, s.preview_time),
                          final_hold=s.final_hold, start=tuple(task.plan.positions[:2].mean(axis=0)) + (0.0,))
    np.testing.assert_allclose(plan.positions, task.plan.positions, atol=1e-12)


def test_fsr_zmp_matches_contact_zmp_in_stance(hoap3_env):
    task = hoap3_env.unwrapped.task
    hoap3_env.reset(seed=1)
    for _ in range(50):
        _, _, terminated, _, info = hoap3_env.step(task.nominal_action.astype(np.float32))
        assert not terminated
    assert info["zmp_valid"] and info["zmp_fsr_valid"]
    assert np.linalg.norm(info["zmp_fsr"] - info["zmp"]) < 2e-3
    assert info["zmp_margin"] > 0.0
    # both soles loaded: the hull reaches across both feet (outer edges step_width + sole width apart)
    verts = np.asarray(info["support_polygon"])[: int(info["support_count"])]
    span = verts[:, 1].max() - verts[:, 1].min()
    assert span == pytest.approx(task.settings.step_width + task.foot.width, abs=3e-3)


def test_policy_is_registered_for_both_walks():
    from agents.controllers.registry import controller_names
    assert "zmp-preview" in controller_names(HOAP3) and "zmp-preview" in controller_names(TEO)
    assert "zmp-preview" not in controller_names("biped_envs/TEOBalance-v0")


def test_policy_kwargs_are_checked(hoap3_env):
    with pytest.raises(TypeError, match="bogus"):
        make_policy("zmp-preview", hoap3_env, bogus=1)
    with pytest.raises(ValueError, match="second_stage_gain"):
        make_policy("zmp-preview", hoap3_env, second_stage_gain=-1.0)


@pytest.mark.parametrize("env_id, policy_kwargs", [
    (HOAP3, {"second_stage": True}),
    pytest.param(TEO, {}, marks=pytest.mark.slow),   # TEO's feed-forward and DCM state (tick, rate histories)
])
def test_policy_state_is_per_row(env_id, policy_kwargs):
    """Rows of a vector env give the same actions as single envs with the same seeds (per-row policy state)."""
    kw = {"episode_seconds": 0.3}
    venv = gym.make_vec(env_id, num_envs=2, **kw)
    pol = make_policy("zmp-preview", venv, **policy_kwargs)
    obs, _ = venv.reset(seed=[4, 5])
    acts = []
    for i in range(20):
        a, _ = pol.predict(obs, None, np.array([i == 0] * 2))
        obs, *_ = venv.step(a)
        acts.append(a)
    venv.close()
    for row, seed in enumerate((4, 5)):
        env = gym.make(env_id, **kw)
        p1 = make_policy("zmp-preview", env, **policy_kwargs)
        o, _ = env.reset(seed=seed)
        for i in range(20):
            a, _ = p1.predict(o, None, np.array([i == 0]))
            np.testing.assert_array_equal(a, acts[i][row])
            o, *_ = env.step(a)
        env.close()


# ------------------------------------------------------------------------------------------- walks
def walk(env_id: str, policy_kwargs: dict | None = None, seed: int = 0, **env_kwargs) -> dict:
    """One zmp-preview episode: fall, steps, distance, and the margin in every single-support sample."""
    env = gym.make(env_id, **env_kwargs)
    task = env.unwrapped.task
    pol = make_policy("zmp-preview", env, **(policy_kwargs or {}))
    obs, _ = env.reset(seed=seed)
    single, terminated = [], False
    start = True
    while True:
        a, _ = pol.predict(obs, None, np.array([start]))
        start = False
        obs, _, terminated, truncated, info = env.step(a)
        if info["phase"] in (SINGLE_LEFT, SINGLE_RIGHT):
            single.append(float(info["zmp_margin"]))
        if terminated or truncated:
            break
    env.close()
    return {"fell": bool(terminated), "steps": int(info["steps_completed"]), "plan_steps": task.plan.n_steps,
            "distance": float(info["distance_m"]), "single_margins": np.array(single), "task": task}


def assert_walked(r: dict, distance: float | None = None) -> None:
    assert not r["fell"]
    assert r["steps"] == r["plan_steps"]
    assert r["single_margins"].size > 0 and r["single_margins"].min() > 0.0, r["single_margins"].min()
    if distance is not None:  # the soles slip a little at each push-off: up to 5 % short
        assert r["distance"] == pytest.approx(distance, abs=max(0.03, 0.05 * distance))


@pytest.mark.slow
def test_hoap3_thesis_walk_12_steps():
    r = walk(HOAP3)
    assert r["plan_steps"] == 13  # 12 advancing steps and the closing step
    assert_walked(r, distance=12 * 0.08)


@pytest.mark.slow
@pytest.mark.parametrize("lateral", [0.012, -0.012])
def test_hoap3_sideways_steps_with_the_second_stage(lateral):
    """Sideways steps (the lead foot on the side of the motion); the first stage alone tips over at step 5."""
    assert_walked(walk(HOAP3, {"second_stage": True}, step_length=0.0, lateral=lateral, steps=6), 6 * abs(lateral))


@pytest.mark.slow
def test_hoap3_thesis_walk_with_the_second_stage():
    assert_walked(walk(HOAP3, {"second_stage": True}), distance=12 * 0.08)


@pytest.mark.slow
@pytest.mark.parametrize("kwargs, distance", [
    ({"step_length": 0.05}, 12 * 0.05),
    ({"step_length": 0.10, "steps": 8}, 8 * 0.10),
    ({"step_length": 0.05, "turn_deg": 10.0, "steps": 9}, None),
    ({"step_length": 0.04, "turn_deg": -10.0, "steps": 9}, None),
    ({"steps": 30}, 30 * 0.08),
    ({"velocity": 0.05, "steps": 10}, 10 * 0.05 * 1.2),
])
def test_hoap3_other_plans(kwargs, distance):
    assert_walked(walk(HOAP3, **kwargs), distance)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1])
def test_teo_walks_10_steps_of_15_cm(seed):
    """TEO (55.9 kg) walks its default plan: 10 steps of 0.15 m and the closing step, no fall, the CoM 1.5 m
    ahead (the soles slip a little at each push-off: within 5 %), the measured ZMP inside the current support
    polygon in single support: all but a lift-off sample or two where the lifting sole still carries a few
    newtons (below the contact threshold) and the ZMP sits on the stance sole's edge (> -1 mm), and 95 % of
    the samples at least 2 cm inside."""
    r = walk(TEO, seed=seed)
    s = r["task"].settings
    assert s.step_length == pytest.approx(0.15) and s.steps >= 10
    assert not r["fell"]
    assert r["steps"] == r["plan_steps"] == s.steps + 1
    assert r["distance"] == pytest.approx(10 * 0.15, rel=0.05)
    m = r["single_margins"]
    assert m.size > 0 and (m > 0.0).mean() >= 0.998 and m.min() > -1e-3, (m.min(), (m > 0).mean())
    assert np.percentile(m, 5) > 0.02


@pytest.mark.slow
def test_teo_falls_without_the_servo_feedforward():
    """The same walk with the servos driven by the bare IK angles (no deflection compensation, velocity lead
    or DCM feedback) falls within the first steps: the feed-forward and the feedback are what carry TEO."""
    r = walk(TEO, {"deflection_compensation": 0.0, "velocity_feedforward": 0.0, "dcm_gain": 0.0})
    assert r["fell"] and r["steps"] <= 3


@pytest.mark.slow
def test_walk_metrics_in_eval():
    res = evaluate(HOAP3, lambda e: make_policy("zmp-preview", e), episodes=2, num_envs=2, progress=False,
                   env_kwargs={"steps": 4})["result"]
    m = res["metrics"]
    assert m["fell"] is False and m["steps_completed"] == 5 and m["steps_completed_min"] == 5
    assert m["distance_m"] == pytest.approx(4 * 0.08, abs=0.04)
    assert m["zmp_margin_min_mm"] > -1e3


# ------------------------------------------------------------------------------------------- reproduction
@pytest.mark.slow
def test_cart_table_tracking_at_the_thesis_setting():
    """Kajita's preview control at the thesis's HOAP-3 numbers (z_c 0.32 m, 0.75 s, 8 cm steps, T = 5 ms):
    ZMP RMS <= 1 mm; with 1.6 s of preview the error all but vanishes."""
    from agents.experiments.reproduce.walk import cart_table_study

    short = cart_table_study(0.32, 0.75)
    long = cart_table_study(0.32, 1.6)
    assert short["rms_mm_total"] <= 1.0
    assert short["max_mm_after_start"] <= 2.5
    assert long["rms_mm_total"] < 0.1 * short["rms_mm_total"]
    assert long["max_mm_total"] < 0.2


@pytest.mark.slow
def test_walking_height_keeps_the_knees_bent():
    from agents.experiments.reproduce.walk import MIN_WALK_KNEE_DEG, walking_height
    from biped_envs.robots.hoap3 import build_hoap3_model, max_com_height

    z, knee = walking_height()
    assert knee >= MIN_WALK_KNEE_DEG
    assert z < max_com_height(build_hoap3_model(), 0.0) < 0.32
    with pytest.raises(ValueError):  # one grid step higher is out of the legs' comfortable reach
        env = gym.make(HOAP3, com_height=z + 0.0025)
        knee_up = float(np.degrees(env.unwrapped.task.pattern_joints[:, [3, 9]].min()))
        if knee_up < MIN_WALK_KNEE_DEG:
            raise ValueError(knee_up)


@pytest.mark.slow
def test_reproduce_thesis_hoap3_walk_end_to_end(tmp_path):
    """`biped reproduce thesis-hoap3-walk` (thesis §6.4.2): the report's contract metrics and figures. The
    cart-table study at the thesis's 0.32 m tracks within RMS 1 mm and 2 mm per axis; the multibody walk completes
    the 13 steps (12 + the closing step) with every single-support ZMP sample inside the support polygon."""
    import json

    from agents.cli import main

    assert main(["reproduce", "thesis-hoap3-walk", "--out", str(tmp_path), "--quiet"]) == 0
    m = json.loads((tmp_path / "results.json").read_text())["metrics"]
    assert not m["fell"] and m["steps_completed"] == 13 and m["distance_m"] > 0.9
    assert m["zmp_rms_mm_cart_table"] <= 1.0
    assert max(m["cart_table"]["z_c=0.32 m, preview 0.75 s, T=5 ms"]["max_mm_xy"]) <= 2.0
    assert m["com_height_m"] < m["com_height_straight_legs_m"] < m["com_height_thesis_m"]
    assert 0.0 < m["zmp_margin_min_mm"] and m["zmp_rms_mm_multibody"] > m["zmp_rms_mm_cart_table"]
    walk = m["walks"]["preview 0.75 s"]
    assert walk["single_inside"] == walk["single_samples"] > 0
    for name in ("report.md", "cart_table_zmp.png", "multibody_zmp.png", "top_view.png", "joint_trajectories.png"):
        assert (tmp_path / name).stat().st_size > 0


# ------------------------------------------------------------------------------------------- servo interpolation
#: a slider on a position servo and one on a rate-integrating servo (ctrl = the target's rate), no contacts
_RAMP_XML = """<mujoco><option timestep="0.002"/><worldbody><body><joint name="a" type="slide" axis="1 0 0"/>
<geom size="0.05" mass="1"/><body><joint name="b" type="slide" axis="0 1 0"/><geom size="0.05" mass="0.5"/>
</body></body></worldbody><actuator><position joint="a" kp="400" kv="20"/>
<general joint="b" dyntype="integrator" gainprm="300" biasprm="0 -300 -15" biastype="affine"/>
</actuator></mujoco>"""


def test_ramped_step_equals_a_manual_mj_step_loop():
    """BatchSim's ramped step against a second method: a plain mj_step loop with the ctrl of each physics step
    written out, ``(1 - i/n) u_prev + (i/n) u`` for the position servo and ``u`` held for the integrator; both
    for one row and for a batch of three (bitwise), ending with the new ctrl in the rows."""
    import mujoco
    from biped_envs.sim import BatchSim

    model = mujoco.MjModel.from_xml_string(_RAMP_XML)
    ramped = model.actuator_dyntype == mujoco.mjtDyn.mjDYN_NONE
    rng = np.random.default_rng(4)
    prev, new = rng.uniform(-0.3, 0.3, (3, 2)), rng.uniform(-0.3, 0.3, (3, 2))
    n = 5
    reference = []
    for row in range(3):
        data = mujoco.MjData(model)
        for i in range(1, n + 1):
            data.ctrl[:] = [prev[row, 0] + (new[row, 0] - prev[row, 0]) * i / n if i < n else new[row, 0], new[row, 1]]
            mujoco.mj_step(model, data)
        reference.append(np.concatenate([data.qpos, data.qvel, data.act]))
    for rows in (1, 3):
        sim = BatchSim(model, rows, n)
        sim.step(new[:rows], prev[:rows], ramped)
        got = np.concatenate([sim.qpos(), sim.qvel(), sim.state[:, sim.qvel_slice.stop:][:, :1]], axis=1)
        np.testing.assert_allclose(got, np.array(reference[:rows]), rtol=0, atol=1e-12)
        held = BatchSim(model, rows, n)
        held.step(new[:rows])
        assert not np.allclose(held.qpos()[:, 0], sim.qpos()[:, 0], atol=1e-9)  # the ramp changes the motion
        assert np.array_equal(held.qpos()[:, 1], sim.qpos()[:, 1])  # the integrator's slider is not ramped
    one, three = BatchSim(model, 1, n), BatchSim(model, 3, n)
    one.step(new[1:2], prev[1:2], ramped)
    three.step(new, prev, ramped)
    assert np.array_equal(one.rows[0], three.rows[1])  # the same bits on both paths, the new ctrl held at the end


@pytest.mark.slow
def test_servo_interpolation_hold_is_the_default_and_linear_ramps_every_servo():
    """``hold`` leaves the walk as it was (bitwise); ``linear`` ramps the position servos only (not the emulator's
    rate-integrating trajectory servos) and changes the motion."""
    import mujoco

    def run(**kw):
        env = gym.make(HOAP3, torso="emulator", episode_seconds=0.1, **kw)
        obs, _ = env.reset(seed=2)
        out = [obs]
        for _ in range(10):
            out.append(env.step(env.unwrapped.task.nominal_action.astype(np.float32))[0])
        task = env.unwrapped.task
        env.close()
        return np.array(out), task

    default, task = run()
    hold, task_hold = run(servo_interpolation="hold")
    linear, task_linear = run(servo_interpolation="linear")
    assert task.ramped_actuators is None and task_hold.ramped_actuators is None
    assert np.array_equal(default, hold)
    m = task_linear.model
    names = [m.actuator(i).name for i in range(m.nu)]
    ramped = {names[i] for i in np.flatnonzero(task_linear.ramped_actuators)}
    assert ramped == {n for n in names if not n.endswith("_trajectory")} and len(ramped) == 12
    assert all(m.actuator_dyntype[i] == mujoco.mjtDyn.mjDYN_INTEGRATOR for i in range(m.nu) if names[i] not in ramped)
    assert not np.array_equal(default, linear)
