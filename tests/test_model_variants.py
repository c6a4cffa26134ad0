"""Every model variant of both robots builds on the installed MuJoCo and keeps the robot's mass properties.

The torso and upper-body variants are MjSpec transformations (:mod:`biped_envs.robots.torso`) that copy spec
elements; this suite builds each of them (both robots, every ``torso`` / ``upper_body`` option, both actuations)
and checks the whole robot's mass against the data sheet, and its CoM and inertia about the CoM against the
articulated model of the same robot: equal for the variants that only weld or lump bodies, CoM only for the
emulator (its mechanism has its own inertia).
"""

from __future__ import annotations

import itertools

import mujoco
import numpy as np
import pytest

from biped_envs.robots import torso as T
from biped_envs.robots.hoap3 import ACTUATION_OPTIONS as HOAP3_ACTUATIONS, HOAP3_SPEC, build_hoap3_model
from biped_envs.robots.teo import (
    ACTUATION_OPTIONS as TEO_ACTUATIONS,
    TEO_SPEC,
    UPPER_BODY_OPTIONS,
    build_teo_model,
)


def _whole_body(model: mujoco.MjModel) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, CoM and inertia about the CoM of every body at ``qpos0`` (world frame), by the parallel-axis sum."""
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    masses = model.body_mass
    mass = float(masses.sum())
    com = masses @ data.xipos / mass
    inertia = np.zeros((3, 3))
    for b in range(model.nbody):
        rot = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - com
        inertia += rot @ np.diag(model.body_inertia[b]) @ rot.T + masses[b] * (d @ d * np.eye(3) - np.outer(d, d))
    return mass, com, inertia


def _emulator_controls(torso: str) -> tuple[str | None, ...]:
    return T.EMULATOR_CONTROLS if torso == "emulator" else (None,)


HOAP3_VARIANTS = [
    dict(torso=torso, actuation=actuation, emulator_control=control)
    for torso, actuation in itertools.product(T.TORSO_VARIANTS, HOAP3_ACTUATIONS)
    for control in _emulator_controls(torso)
]
TEO_VARIANTS = [dict(upper_body=u, actuation=a) for u, a in itertools.product(UPPER_BODY_OPTIONS, TEO_ACTUATIONS)] + [
    dict(upper_body="articulated", torso=torso, actuation=actuation, emulator_control=control)
    for torso, actuation in itertools.product(T.TORSO_VARIANTS, TEO_ACTUATIONS)
    for control in _emulator_controls(torso)
]


def _check_against(model: mujoco.MjModel, reference: mujoco.MjModel, sheet_mass: float, inertia: bool) -> None:
    mass, com, inertia_com = _whole_body(model)
    ref_mass, ref_com, ref_inertia = _whole_body(reference)
    assert mass == pytest.approx(sheet_mass, rel=2e-3)  # the data sheet's total, rounded there
    assert mass == pytest.approx(ref_mass, rel=1e-12)
    np.testing.assert_allclose(com, ref_com, atol=1e-12)
    if inertia:
        np.testing.assert_allclose(inertia_com, ref_inertia, atol=1e-10)


@pytest.mark.parametrize("kwargs", HOAP3_VARIANTS, ids=lambda k: "-".join(str(v) for v in k.values() if v))
def test_hoap3_variant_mass_com_inertia(kwargs):
    model = build_hoap3_model(**kwargs)
    assert model.sensor(T.FORCE_SENSOR).dim[0] == 3 and model.sensor(T.TORQUE_SENSOR).dim[0] == 3
    _check_against(model, build_hoap3_model("full"), HOAP3_SPEC.published["mass"],
                   inertia=kwargs["torso"] != "emulator")


@pytest.mark.parametrize("kwargs", TEO_VARIANTS, ids=lambda k: "-".join(str(v) for v in k.values() if v))
def test_teo_variant_mass_com_inertia(kwargs):
    model = build_teo_model(**kwargs)
    if kwargs["upper_body"] == "none":
        assert float(model.body_mass.sum()) == pytest.approx(TEO_SPEC.published["lower_body_mass"], rel=1e-6)
        return
    if "torso" in kwargs:
        assert model.sensor(T.FORCE_SENSOR).dim[0] == 3
    _check_against(model, build_teo_model("articulated"), TEO_SPEC.published["mass"],
                   inertia=kwargs.get("torso") != "emulator")


def test_element_attributes_copies_every_field_of_the_installed_mujoco():
    """A geom and a sensor copied by :func:`element_attributes` equal their sources in every settable field the
    installed bindings define; placement (pos, quat, orientation alternative, fromto) is left to the caller."""
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="a")
    src = body.add_geom(name="g", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.2, 0.3], rgba=[1, 0, 0, 1],
                        friction=[0.7, 0.01, 0.002], condim=4, priority=2, margin=0.01, gap=0.005, group=3)
    src.solref = [0.03, 1.5]
    src.alt.euler = [0.1, 0.2, 0.3]
    site = body.add_site(name="s")
    sensor = spec.add_sensor(name="f", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE,
                             objname="s", cutoff=5.0, noise=0.1)
    attrs = T.element_attributes(src)
    assert not {"pos", "quat", "alt", "fromto"} & set(attrs)
    assert {"friction", "solref", "condim", "priority", "margin", "gap", "group", "rgba", "size"} <= set(attrs)
    sensor_attrs = T.element_attributes(sensor)
    spec.delete(src)
    spec.delete(sensor)
    copy = spec.worldbody.add_body(name="b").add_geom()
    for key, value in attrs.items():
        setattr(copy, key, value)
    for key, value in attrs.items():
        got = getattr(copy, key)
        numeric = isinstance(value, (np.ndarray, float, list))
        assert np.array_equal(got, value, equal_nan=True) if numeric else got == value, key
    sensor_copy = spec.add_sensor()
    for key, value in sensor_attrs.items():
        setattr(sensor_copy, key, value)
    model = spec.compile()
    assert model.geom("g").condim[0] == 4 and model.geom("g").priority[0] == 2
    np.testing.assert_allclose(model.geom("g").solref, [0.03, 1.5])
    assert model.sensor("f").type[0] == mujoco.mjtSensor.mjSENS_FORCE and model.sensor("f").cutoff[0] == 5.0
    assert model.sensor("f").objid[0] == model.site(site.name).id
