"""The same sweep on a Dask cluster (two worker processes on loopback)."""

import os
import signal
import time

import pytest

import vehsim

distributed = pytest.importorskip("dask.distributed")

import vehsim.dask  # noqa: E402  (after the skip: the module needs dask)

SWEEP = """
name = "dask"
methods = ["recursive", "superelement"]
set = { "run.end_time" = 1.0 }
[[parameter]]
path = "bodies.chassis.mass"
from = 1200.0
to = 1600.0
count = 30
[[parameter]]
path = "run.speed"
values = [3.0, 6.0]
"""


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(
        n_workers=2,
        processes=True,
        threads_per_worker=1,
        dashboard_address="127.0.0.1:0",
        host="127.0.0.1",
    ) as cluster, distributed.Client(cluster) as client:
        yield client


def test_a_sweep_on_a_cluster_equals_the_local_sweep(client):
    s = vehsim.Sweep(SWEEP)
    local = vehsim.sweep(s)
    on_cluster = vehsim.dask.sweep(s, client, chunk=7)
    assert on_cluster.rows == local.rows == 120
    assert on_cluster.equals(local)
    # The default parts too.
    assert vehsim.dask.sweep(s, client).equals(local)


def test_a_sweep_file_on_a_cluster(client, root):
    path = root / "examples" / "sweeps" / "spring-speed.toml"
    assert vehsim.dask.sweep(path, client).equals(vehsim.sweep(path))


def test_a_worker_killed_mid_sweep_loses_nothing(client):
    s = vehsim.Sweep(SWEEP.replace("count = 30", "count = 60").replace("1.0 }", "2.0 }"))
    local = vehsim.sweep(s)
    futures = vehsim.dask.submit(s, client, chunk=2)
    # Once the first part is back, kill a worker that still has parts.
    futures[0].result()
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)
    table = vehsim.dask.gather(futures)
    assert table.rows == local.rows == 240
    assert table.equals(local)
    cases = list(table["case"])
    assert cases == sorted(cases) and len(set(cases)) == 120
    # The cluster has its two workers again (the nanny restarts the killed one).
    deadline = time.time() + 60
    while len(client.scheduler_info()["workers"]) < 2 and time.time() < deadline:
        time.sleep(0.1)
    assert len(client.scheduler_info()["workers"]) == 2


def test_a_cluster_never_runs_a_stale_model(client, root, tmp_path):
    # Two sweeps with the same spec, the model file edited between them:
    # each cluster table is the local table of the model as it then was
    # (the workers once kept the first model by the spec's text).
    model = tmp_path / "model.toml"
    paper = (root / "models" / "paper-vehicle.toml").read_text()
    model.write_text(paper)
    assert "stiffness = 2.764e5" in paper
    spec = tmp_path / "sweep.toml"
    spec.write_text('model = "model.toml"\n' + SWEEP)
    before = vehsim.dask.sweep(spec, client, chunk=10)
    assert before.equals(vehsim.sweep(spec))
    model.write_text(paper.replace("stiffness = 2.764e5", "stiffness = 1.764e5", 1))
    after = vehsim.dask.sweep(spec, client, chunk=10)
    assert after.equals(vehsim.sweep(spec))
    assert not after.equals(before)
    # A worker that reads other files than its client checked refuses the
    # part instead of running another model.
    model.write_text(paper.replace("stiffness = 2.764e5", "stiffness = 1.5e5", 1))
    stale = vehsim.Sweep.from_file(spec)
    model.write_text(paper)
    with pytest.raises(vehsim.VehsimError, match="this worker reads other files than the client checked"):
        vehsim.dask.sweep(stale, client, chunk=60)


def test_parts_cover_every_case_once():
    assert vehsim.dask.parts(5, 2) == [[0, 1], [2, 3], [4]]
    with pytest.raises(ValueError):
        vehsim.dask.parts(5, 0)
