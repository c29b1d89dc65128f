"""The Python package's API: models, parameters, runs, comparison, sweeps
and their errors."""

import math
import pickle

import numpy as np
import pytest

import vehsim

SHORT_SWEEP = """
name = "short"
methods = ["recursive", "cartesian"]
set = { "run.end_time" = 0.5 }
[[parameter]]
path = "springs.front_spring.stiffness"
values = [2.0e5, 3.0e5]
[[parameter]]
path = "run.speed"
values = [3.0, 5.0, 7.0]
"""


def test_models_load_from_the_default_a_file_and_text(root):
    paper = vehsim.Model.paper_vehicle()
    assert paper.name == "paper-vehicle"
    assert paper.coordinates == ["x_B", "y_B", "theta_B", "d_2", "d_3"]
    assert paper.dof == 5
    car = vehsim.Model.from_file(root / "models" / "full-car.toml")
    assert car.dof == 10
    again = vehsim.Model.from_toml(paper.to_toml())
    assert again.get("bodies.chassis.mass") == paper.get("bodies.chassis.mass") == 1427.25


def test_parameters_are_read_and_set_by_path():
    m = vehsim.Model.paper_vehicle()
    assert m.get("springs.front_spring.stiffness") == 2.764e5
    assert m.get("joints.front_strut.point.0") == 1.2
    m.set("springs.front_spring.stiffness", 3.0e5)
    m.set("run.speed", 6)
    assert m.get("springs.front_spring.stiffness") == 3.0e5
    assert m.get("run.speed") == 6.0
    assert "stiffness = 300000.0" in m.to_toml()


def test_bad_paths_and_values_are_vehsim_errors_and_change_nothing():
    m = vehsim.Model.paper_vehicle()
    with pytest.raises(vehsim.VehsimError, match="no element named 'front_sprin'"):
        m.get("springs.front_sprin.stiffness")
    with pytest.raises(vehsim.VehsimError, match="names a string, not a number"):
        m.set("road.kind", 1.0)
    with pytest.raises(vehsim.VehsimError, match="body 'chassis': mass must be"):
        m.set("bodies.chassis.mass", -1.0)
    assert m.get("bodies.chassis.mass") == 1427.25
    with pytest.raises(vehsim.VehsimError, match="cannot read"):
        vehsim.Model.from_file("/no/such/model.toml")
    with pytest.raises(vehsim.VehsimError, match="line 1"):
        vehsim.Model.from_toml("this is not toml")
    assert issubclass(vehsim.VehsimError, Exception)


def test_equilibrium_is_the_runs_start():
    m = vehsim.Model.paper_vehicle()
    eq = m.equilibrium()
    assert eq["coordinates"] == m.coordinates
    assert eq["q"].shape == (5,) and eq["q"].dtype == np.float64
    assert eq["residual"] < 1e-8
    # The tires carry the vehicle's weight.
    weight = (1427.25 + 2 * 118.5) * 9.81
    assert math.isclose(eq["tire_forces"].sum(), weight, rel_tol=1e-9)
    run = m.simulate(t_end=0.1)
    assert np.allclose(run["y_B"][0], eq["q"][1], rtol=0, atol=1e-15)


def test_models_with_closed_loops_run_compare_sweep_and_rest(root):
    andrews = vehsim.Model.from_file(root / "models" / "andrews.toml")
    assert andrews.dof == 10  # tree coordinates; one degree of freedom
    # The equilibrium on the constraint manifold: one independent coordinate.
    eq = andrews.equilibrium()
    assert list(eq["unknowns"]) == ["beta"]
    assert abs(eq["unknowns"]["beta"]) < 1e-10
    # Every method runs the mechanism and agrees with the others.
    c = andrews.compare(repeat=1)
    assert c["agree"] is True and c["skipped"] == []
    # Every method against the test set's published solution at 0.03 s.
    assert all(r["reference_deviation"] < 1e-8 for r in c["runs"])
    assert sorted(r["method"] for r in c["runs"]) == sorted(vehsim.METHODS)
    for method in vehsim.METHODS:
        run = andrews.simulate(method=method)
        assert abs(run["beta"][-1] - 15.81077119629904) < 1e-6, method
    # A sweep of the drive torque, the loops closed in every run.
    text = f"""
name = "andrews-drive"
model = "{(root / "models" / "andrews.toml").as_posix()}"
methods = ["recursive", "superelement"]
[[parameter]]
path = "actuators.drive.force"
values = [0.02, 0.033]
[[metric]]
column = "beta"
stats = ["max"]
"""
    t = vehsim.Sweep(text).run()
    assert list(t["status"]) == ["ok"] * 4
    assert max(t["constraint_violation.max"]) < 1e-10
    recursive = [b for b, m in zip(t["beta.max"], t["method"]) if m == "recursive"]
    assert recursive[1] > recursive[0]  # a stronger drive turns further


def test_simulate_returns_named_numpy_columns():
    m = vehsim.Model.paper_vehicle()
    run = m.simulate(method="velocity-transform", dt=0.002, t_end=1.0)
    assert run.names[:3] == ["t", "x_B", "y_B"]
    assert run.names[-1] == "d_3_ddot"
    assert run.data.shape == (501, 16)
    assert run["t"][-1] == pytest.approx(1.0)
    assert run["y_B"].dtype == np.float64 and run["y_B"].shape == (501,)
    assert set(run) == set(run.names) and len(run) == 16
    cart = m.simulate(method="cartesian", dt=0.002, t_end=1.0)
    assert "constraint_violation" in cart.names
    assert np.max(np.abs(cart["y_B"] - run["y_B"])) < 1e-8
    with pytest.raises(KeyError, match="no column 'z_B'"):
        run["z_B"]
    pandas = pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == run.names and len(frame) == 501


def test_bad_runs_are_vehsim_errors():
    m = vehsim.Model.paper_vehicle()
    with pytest.raises(vehsim.VehsimError, match="unknown method 'recursiv'"):
        m.simulate(method="recursiv")
    with pytest.raises(vehsim.VehsimError, match="beyond RK4's stability limit"):
        m.simulate(dt=0.05)
    with pytest.raises(vehsim.VehsimError, match="positive finite number of seconds"):
        m.simulate(dt=-1.0)


def test_compare_is_the_papers_study():
    c = vehsim.Model.paper_vehicle().compare(repeat=1, t_end=1.0)
    assert c["agree"] is True
    assert [r["method"] for r in c["runs"]] == list(vehsim.METHODS)
    for r in c["runs"]:
        assert r["median_ms"] > 0
        assert set(r["deviation"]) == {"y_B", "y_B_dot", "y_B_ddot"}
        assert r["deviation"]["y_B"] <= r["tolerance"]["y_B"]
    recursive = [r for r in c["runs"] if r["method"] == "recursive"][0]
    assert recursive["ratio"] == 1.0


def test_a_sweep_returns_its_table():
    s = vehsim.Sweep(SHORT_SWEEP)
    assert (s.name, s.cases, s.methods) == ("short", 6, ["recursive", "cartesian"])
    assert s.columns[:4] == ["case", "method", "springs.front_spring.stiffness", "run.speed"]
    t = vehsim.sweep(s)
    assert t.rows == 12 and t.names == s.columns
    assert t["case"].dtype == np.int64 and list(t["case"][:4]) == [0, 0, 1, 1]
    assert t["method"][:2] == ["recursive", "cartesian"]
    assert list(t["run.speed"][:6]) == [3.0, 3.0, 5.0, 5.0, 7.0, 7.0]
    assert t["status"] == ["ok"] * 12 and t["error"] == [None] * 12
    assert np.isnan(t["constraint_violation.max"][0]) and t["constraint_violation.max"][1] < 1e-8
    # One run of a case is the model with the case's values.
    m = vehsim.Model.paper_vehicle()
    m.set("springs.front_spring.stiffness", 3.0e5)
    m.set("run.speed", 5.0)
    run = m.simulate(t_end=0.5)
    k = 8  # case 4 (3e5, 5 m/s), recursive
    assert (t["case"][k], t["method"][k]) == (4, "recursive")
    assert t["y_B.max"][k] == run["y_B"].max()
    # (numpy sums pairwise, the sweep in order: equal to round-off)
    assert t["y_B_ddot.rms"][k] == pytest.approx(math.sqrt(np.mean(run["y_B_ddot"] ** 2)), rel=1e-14)
    # The same table on one thread, and from parts.
    assert vehsim.sweep(s, jobs=1).equals(t)
    parts = [s.run_cases([3, 4, 5]), s.run_cases([0, 1, 2])]
    assert vehsim.Table.concat(parts).equals(t)
    assert pickle.loads(pickle.dumps(s)).run().equals(t)


def test_a_sweep_writes_its_files_and_keeps_failed_cases(tmp_path):
    s = vehsim.Sweep(SHORT_SWEEP.replace("values = [3.0, 5.0, 7.0]", "values = [3.0, 5.0, 7.0]\n[[parameter]]\npath = \"run.step\"\nvalues = [0.001, 0.05]"))
    t = s.run(out=tmp_path / "out")
    assert (tmp_path / "out" / "results.csv").is_file()
    assert t.rows == 24
    failed = [k for k, st in enumerate(t["status"]) if st == "failed"]
    assert len(failed) == 12
    assert all("beyond RK4's stability limit" in t["error"][k] for k in failed)
    assert all(np.isnan(t["y_B.max"][k]) for k in failed)
    pandas = pytest.importorskip("pandas")
    frame = pandas.read_csv(tmp_path / "out" / "results.csv")
    assert list(frame.columns) == t.names and len(frame) == 24
    assert np.array_equal(frame["y_B.max"].to_numpy(), t["y_B.max"], equal_nan=True)


def test_bad_sweeps_are_vehsim_errors(tmp_path):
    with pytest.raises(vehsim.VehsimError, match="parameter 1 \\(run.sped\\)"):
        vehsim.Sweep('[[parameter]]\npath = "run.sped"\nvalues = [1.0]')
    with pytest.raises(vehsim.VehsimError, match="case 1 \\(bodies.chassis.mass = -5\\)"):
        vehsim.Sweep('[[parameter]]\npath = "bodies.chassis.mass"\nvalues = [1000.0, -5.0]')
    with pytest.raises(vehsim.VehsimError, match="cannot read"):
        vehsim.sweep(tmp_path / "missing.toml")
    s = vehsim.Sweep(SHORT_SWEEP)
    with pytest.raises(vehsim.VehsimError, match="beyond the sweep's 6 cases"):
        s.run_cases([6])
    with pytest.raises(vehsim.VehsimError, match="jobs must be at least 1"):
        s.run(jobs=0)


def test_huge_sweeps_and_thread_counts_are_refused_before_anything_runs():
    # These counts once killed the interpreter (an 800 GB allocation) or
    # raised a PanicException ("capacity overflow").
    for count in [18446744073709551615, 100000000000, 1000000000]:
        text = f'[[parameter]]\npath = "run.speed"\nfrom = 1.0\nto = 2.0\ncount = {count}'
        with pytest.raises(vehsim.VehsimError, match=f"count must be at most 100000000 .*, got {count}"):
            vehsim.Sweep(text)
    s = vehsim.Sweep(SHORT_SWEEP)
    with pytest.raises(vehsim.VehsimError, match="jobs must be at most .* threads per core"):
        s.run(jobs=100000)


def test_compare_refuses_what_the_cli_refuses():
    m = vehsim.Model.paper_vehicle()
    for repeat in [0, 1001]:
        with pytest.raises(vehsim.VehsimError, match=f"repeat must be a whole number of timed runs from 1 to 1000, got {repeat}"):
            m.compare(repeat=repeat, t_end=0.1)


def test_duplicate_element_names_are_refused(root):
    text = (root / "models" / "full-car-class-c.toml").read_text()
    with pytest.raises(vehsim.VehsimError, match="duplicate tire name 'tire_fl'"):
        vehsim.Model.from_toml(text.replace('name = "tire_fr"', 'name = "tire_fl"'))


def test_the_shipped_example_sweep_runs(root):
    t = vehsim.sweep(root / "examples" / "sweeps" / "spring-speed.toml")
    assert t.rows == 60 and set(t["status"]) == {"ok"}


def test_kinematics_of_the_hmmwvs_corners(root):
    hmmwv = vehsim.Model.from_file(root / "models" / "hmmwv.toml")
    assert hmmwv.corners == ["fl", "fr", "rl", "rr"]
    travel = [float(t) for t in np.linspace(-0.1, 0.1, 21)]
    fl = hmmwv.kinematics("fl", travel)
    fr = hmmwv.kinematics("fr", travel)
    assert fl["side"] == "left" and fr["side"] == "right"
    assert fl["elements"] == ["spring_fl", "shock_fl"]
    # Mirror images, zero at the design pose, camber gained in bump.
    np.testing.assert_allclose(fl["camber"], fr["camber"], atol=1e-9)
    np.testing.assert_allclose(fl["toe"], fr["toe"], atol=1e-9)
    assert abs(fl["camber"][10]) < 1e-12 and abs(fl["toe"][10]) < 1e-12
    assert fl["camber"][0] > 0 > fl["camber"][-1]
    assert fl["motion_ratios"].shape == (21, 2)
    assert abs(fl["roll_centre_height"][10] - 0.3507619) < 1e-6
    # A translational strut: no kingpin, the spring one to one.
    car = vehsim.Model.from_file(root / "models" / "full-car.toml")
    strut = car.kinematics("fl", [0.0, 0.05])
    assert np.isnan(strut["caster"]).all()
    assert list(strut["motion_ratios"][:, 0]) == [-1.0, -1.0]
    with pytest.raises(vehsim.VehsimError, match="no corner 'front'"):
        hmmwv.kinematics("front", [0.0])
    with pytest.raises(vehsim.VehsimError, match="locks at a wheel travel"):
        hmmwv.kinematics("fl", [0.6])
    with pytest.raises(vehsim.VehsimError, match="is planar"):
        vehsim.Model.paper_vehicle().kinematics("front", [0.0])
