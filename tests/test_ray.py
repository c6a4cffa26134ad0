"""The Ray backends (the optional ``ray`` extra): ``biped sweep --backend ray`` gives the local backend's tables,
and ``biped train --backend ray`` (SB3 fed by native vector envs in Ray actors) the local run's rows and
learning curve. One local Ray instance (2 CPUs, no dashboard) serves the module."""

from __future__ import annotations

import json

import numpy as np
import pytest

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install -e '.[ray]')")

pytestmark = pytest.mark.slow

DIP = "biped_envs/DoublePendulum-v0"


@pytest.fixture(scope="module", autouse=True)
def local_ray():
    started = not ray.is_initialized()
    if started:
        ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield
    if started:
        ray.shutdown()


def test_ray_sweep_tables_equal_local(tmp_path):
    from agents.experiments import sweep as sweep_mod

    spec = {"env": DIP, "policies": ["lqr", "zero"], "seeds": 2, "episodes": 2,
            "env_kwargs": {"episode_seconds": 0.3, "randomization": "mild"},
            "grid": {"push_schedule": [[[0.05, 10.0, 0.0]], [[0.05, 60.0, 0.0]]]}}
    local = sweep_mod.sweep(spec, tmp_path / "local", backend="local", workers=1, progress=False)
    remote = sweep_mod.sweep(spec, tmp_path / "ray", backend="ray", workers=2, progress=False)
    assert remote == local
    for name in ("results.csv", "results.json", "results.md"):
        assert (tmp_path / "ray" / name).read_text() == (tmp_path / "local" / name).read_text()
    assert json.loads((tmp_path / "ray" / "run.json").read_text())["backend"] == "ray"


def _meta(num_envs: int) -> dict:
    from agents.rl import config as rlconfig

    cfg = rlconfig.resolve("ppo", DIP, None, {"num_envs": num_envs, "env_kwargs": {"randomization": "mild"}})
    return {"env": DIP, "algo": "ppo", "seed": 0, "residual": None, "config": cfg}


def test_ray_vec_env_rows_equal_the_local_native_vec_env():
    from agents.rl.ray_backend import RayVecEnv
    from agents.rl.run_env import make_run_env

    meta = _meta(5)
    local, remote = make_run_env(meta), RayVecEnv(meta, 5, workers=2)
    try:
        assert remote.num_envs == 5 and remote.observation_space == local.observation_space
        local.seed(7)
        remote.seed(7)
        np.testing.assert_array_equal(remote.reset(), local.reset())
        assert [i["randomization/friction"] for i in remote.reset_infos] == \
            [i["randomization/friction"] for i in local.reset_infos]
        rng = np.random.default_rng(0)
        for _ in range(40):
            action = rng.uniform(-1, 1, (5, 2))
            local.step_async(action)
            remote.step_async(action)
            lo, lr, ld, li = local.step_wait()
            ro, rr, rd, ri = remote.step_wait()
            np.testing.assert_array_equal(ro, lo)
            np.testing.assert_array_equal(rr, lr)
            np.testing.assert_array_equal(rd, ld)
            assert [sorted(i) for i in ri] == [sorted(i) for i in li]
        assert remote.get_attr("num_envs", [0, 4]) == [3, 2]   # each row's worker holds its share
    finally:
        local.close()
        remote.close()


def test_train_backend_ray_follows_the_local_curve(tmp_path):
    import torch

    from agents.rl.train import train

    overrides = {"total_timesteps": 512, "num_envs": 4, "n_steps": 64, "batch_size": 128, "n_epochs": 2,
                 "eval": {"freq": 0}, "checkpoint": {"freq": 0}}
    runs = {}
    for backend in ("local", "ray"):
        runs[backend] = train(DIP, "ppo", overrides=overrides, seed=3, run_dir=tmp_path / backend, progress=False,
                              backend=backend, workers=2)
    for name in ("model.zip", "vecnormalize.pkl", "config.yaml", "status.json"):
        assert (tmp_path / "ray" / name).is_file()
    from stable_baselines3 import PPO

    local = PPO.load(str(tmp_path / "local" / "model.zip"), device="cpu").policy.state_dict()
    remote = PPO.load(str(tmp_path / "ray" / "model.zip"), device="cpu").policy.state_dict()
    assert all(torch.equal(local[k], remote[k]) for k in local)
    assert json.loads((tmp_path / "ray" / "status.json").read_text())["status"] == "finished"


def test_sweep_joins_an_existing_cluster(tmp_path):
    """``--address HOST:PORT`` joins a cluster started by ``ray start --head`` (a separate process tree, as
    on a real cluster's head node) and gives the local backend's tables."""
    import os
    import shutil
    import signal
    import socket
    import subprocess
    import sys
    import tempfile
    import time

    import yaml

    ray_cli = shutil.which("ray", path=os.path.dirname(sys.executable)) or shutil.which("ray")
    assert ray_cli, "the ray extra installs the `ray` command"
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    spec = {"env": DIP, "policies": ["lqr"], "seeds": 2, "episodes": 1,
            "env_kwargs": {"episode_seconds": 0.3},
            "grid": {"push_schedule": [[[0.05, 10.0, 0.0]], [[0.05, 60.0, 0.0]]]}}
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(spec))
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
    head = tempfile.mkdtemp(prefix="ray", dir="/tmp")   # short: Ray's AF_UNIX socket paths are <= 107 bytes
    # --block keeps the head in the foreground of its own process group: stopping that group stops this cluster
    # only (`ray stop` would stop every Ray instance on the machine)
    proc = subprocess.Popen([ray_cli, "start", "--head", "--block", "--node-ip-address", "127.0.0.1", "--port",
                             str(port), "--num-cpus", "2", "--include-dashboard", "false", "--temp-dir", head],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.monotonic() + 120
    while True:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        assert proc.poll() is None and time.monotonic() < deadline, "ray start --head did not come up"
        time.sleep(0.5)
    try:
        for backend, extra in (("local", ["--workers", "1"]), ("ray", ["--address", f"127.0.0.1:{port}"])):
            subprocess.run([sys.executable, "-m", "agents.cli", "sweep", str(tmp_path / "sweep.yaml"),
                            "--backend", backend, *extra, "--out", str(tmp_path / backend)],
                           env=env, check=True, capture_output=True, timeout=300)
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=120)
        shutil.rmtree(head, ignore_errors=True)
    for name in ("results.csv", "results.json", "results.md"):
        assert (tmp_path / "ray" / name).read_text() == (tmp_path / "local" / name).read_text()
    assert json.loads((tmp_path / "ray" / "run.json").read_text())["address"] == f"127.0.0.1:{port}"
