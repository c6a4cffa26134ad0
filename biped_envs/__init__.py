"""biped-envs: Gymnasium environments for biped balance and gait on MuJoCo.

Importing this package registers the environment ids with Gymnasium; it imports neither
torch nor stable-baselines3. Each id has a native ``vector_entry_point`` so
``gym.make_vec(id, num_envs=N)`` returns a :class:`~biped_envs.vector.BipedVectorEnv`
stepping all N physics states in MuJoCo's native threads.

Before anything imports ``mujoco``, :func:`biped_envs.gl.configure` picks a headless OpenGL platform
(``MUJOCO_GL=egl``, else ``osmesa``) on Linux without a display where ``MUJOCO_GL`` is unset.
"""

from __future__ import annotations

from . import gl as _gl

_gl.configure()  # must run before mujoco is imported (MuJoCo reads MUJOCO_GL once, at import)

from gymnasium.envs.registration import register, registry  # noqa: E402

__version__ = "0.1.0"

#: id -> (task factory "module:function", one-line description)
ENV_IDS: dict[str, tuple[str, str]] = {
    "biped_envs/AnklePrototype-v0": (
        "biped_envs.platforms:make_ankle_task",
        "TEO ankle prototype: 2-DOF inverted pendulum (10 kg, 1 m) on TEO's ankle and foot"),
    "biped_envs/DoublePendulum-v0": (
        "biped_envs.platforms:make_dip_task",
        "lower body as a sagittal double inverted pendulum (ankle + hip, 50 + 20 kg)"),
    "biped_envs/TEOBalance-v0": (
        "biped_envs.platforms:make_teo_balance_task",
        "TEO (55.9 kg) standing balance in its nominal pose under optional random pelvis pushes"),
    "biped_envs/TEOSquat-v0": (
        "biped_envs.platforms:make_teo_squat_task",
        "TEO bends its knees twice in 8 s along a minimum-jerk CoM-height reference, ZMP in the support polygon"),
    "biped_envs/HOAP3Walk-v0": (
        "biped_envs.platforms:make_hoap3_walk_task",
        "HOAP-3 (8.8 kg) walks a footstep plan (default: the thesis's 12 steps of 8 cm) along a ZMP-preview pattern"),
    "biped_envs/TEOWalk-v0": (
        "biped_envs.platforms:make_teo_walk_task",
        "TEO walks a footstep plan (default: 10 steps of 0.15 m) along a ZMP-preview pattern"),
    "biped_envs/HOAP3Joystick-v0": (
        "biped_envs.platforms:make_hoap3_joystick_task",
        "HOAP-3 walks on velocity commands (v_x, v_y, yaw rate) resampled every 2-6 s, footsteps planned online"),
    "biped_envs/TEOJoystick-v0": (
        "biped_envs.platforms:make_teo_joystick_task",
        "TEO walks on velocity commands (v_x, v_y, yaw rate) resampled every 2-6 s, footsteps planned online"),
}


def _register() -> None:
    for env_id, (factory, _) in ENV_IDS.items():
        if env_id in registry:
            continue
        register(id=env_id, entry_point="biped_envs.factory:make_env",
                 vector_entry_point="biped_envs.factory:make_vector_env",
                 kwargs={"task_factory": factory})


_register()
