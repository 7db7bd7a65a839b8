"""The Python package against the CLI, the Rust statistics and the physics it drives.

Each test states what it checks against: the CLI's own run on the same configuration (bits,
messages), summary.json (statistics), or an exact consequence of a control (a strain that
cannot change while both walls are at rest)."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import polydem

SHORT = dict(strain=0.05, threads=1)


def cli_run(cli, packing, out, *flags):
    done = subprocess.run(
        [cli, "shear", "--packing", str(packing), "--out", str(out), "--quiet", *flags],
        capture_output=True, text=True)
    return done


def summary(out):
    return json.loads((Path(out) / "summary.json").read_text())


def test_import_works_from_any_directory(tmp_path):
    code = "import polydem; print(polydem.__version__, polydem.Shear.__name__)"
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split()[1] == "Shear"


def test_packing_round_trips_bit_for_bit(packing_200, tmp_path):
    p = polydem.Packing.read(packing_200)
    assert len(p) == 200 and len(p.vertices) == 200
    copy = tmp_path / "copy.json"
    p.write(copy)
    q = polydem.Packing.read(copy)
    for a, b in zip(p.vertices, q.vertices):
        assert a.shape[1] == 2 and np.array_equal(a, b)
    assert copy.read_bytes() == Path(packing_200).read_bytes()
    # The tessellation memory `generate` reports, a share in [0, 1].
    share = p.preparation["tessellation_memory"]
    assert 0.0 <= share <= 1.0


def test_bad_generate_options_raise_the_cli_messages():
    with pytest.raises(ValueError, match="needs --orientation H, V, HR or VR"):
        polydem.generate(particles=200, aspect=2.0)
    with pytest.raises(ValueError, match="invalid value '0' for '--particles"):
        polydem.generate(particles=0)
    with pytest.raises(ValueError, match="is not an option here"):
        polydem.generate(out="x.json")


def test_bad_configuration_raises_the_cli_message(cli, packing_200, tmp_path):
    # Against the CLI's own message for the same key and value (stderr, exit code 2).
    done = cli_run(cli, packing_200, tmp_path / "cli", "--friction", "-1")
    assert done.returncode == 2
    with pytest.raises(ValueError) as e:
        polydem.Shear(tmp_path / "py", packing=packing_200, friction=-1)
    assert str(e.value) in done.stderr
    with pytest.raises(ValueError, match="unknown key `frictoin`; the closest valid key is `friction`"):
        polydem.Shear(tmp_path / "py", {"frictoin": 0.3}, packing=packing_200)
    with pytest.raises(ValueError, match='strain = "a": must be a number'):
        polydem.resolve_config({"strain": "a"})
    assert not (tmp_path / "py").exists(), "nothing is created for bad input"
    # A config file's errors keep the file's line numbers, as on the command line.
    bad = tmp_path / "bad.toml"
    bad.write_text("strain = 0.1\nveloctiy = 0.2\n")
    with pytest.raises(ValueError, match=r"line 2: unknown key `veloctiy`"):
        polydem.Shear(tmp_path / "py", bad)


def test_keywords_follow_the_cli_rules():
    assert polydem.resolve_config(strain=2.0)["steady_from"] == 1.0
    assert polydem.resolve_config({"steady_from": 0.3}, strain=2.0)["steady_from"] == 1.0
    assert polydem.resolve_config(strain=2.0, steady_from=0.3)["steady_from"] == 0.3


def test_paused_run_with_callbacks_equals_the_cli_run_bit_for_bit(cli, packing_200, tmp_path):
    assert cli_run(cli, packing_200, tmp_path / "cli", "--strain", "0.05", "--threads", "1").returncode == 0
    sim = polydem.Shear(tmp_path / "py", packing=packing_200, **SHORT)
    first = sim.run(strain=0.02)
    assert first["ending"] == "interrupted" and 0.019 < first["strain"] < 0.021
    steps = []
    sim.every(50, lambda v: steps.append(v.step))
    sim.run(steps=1000)
    assert sim.step == first["step"] + 1000
    end = sim.run()
    assert end["ending"] == "completed"
    with pytest.raises(ValueError, match="completed at γ = 0.05 already"):
        sim.run()
    assert steps and all(s % 50 == 0 for s in steps) and steps[-1] == end["step"] - end["step"] % 50
    assert sim.state_hash() == summary(tmp_path / "cli")["state_hash"] == summary(tmp_path / "py")["state_hash"]
    for f in ["series.csv", "layers.csv", "contacts_end.csv", "profile.csv", "packing_end.json"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_state_arrays_describe_the_cell(packing_200, tmp_path):
    sim = polydem.Shear(tmp_path / "py", packing=packing_200, **SHORT)
    sim.run(steps=200)
    g, c, w = sim.grains(), sim.contacts(), sim.walls()
    n = len(g["id"])
    assert n == 200 and np.all(np.diff(g["id"].astype(np.int64)) > 0)
    assert g["position"].shape == (n, 2) and len(g["vertices"]) == n
    # Each grain's vertices surround its position (the centroid).
    for x, v in zip(g["position"], g["vertices"]):
        assert np.allclose(v.mean(axis=0), x, atol=1e-3)
    assert set(np.unique(g["wall"])) == {0, 1, 2}
    assert np.all(c["force_normal"] > 0) and np.allclose(np.linalg.norm(c["normal"], axis=1), 1.0)
    assert w["top"]["x"] == {"mode": "velocity", "velocity": -0.2}
    m = sim.measurements()
    assert m["step"] <= sim.clock()["step"]
    # The top wall's contact force balances the applied F_n = p L within 2 % (the wall's inertia).
    assert m["normal_force"] == pytest.approx(sim.normal_force, rel=0.02)
    # F_n = p L with the default p = 1.6e5 N/m and the cell's period L (summary.json's width).
    assert sim.normal_force == pytest.approx(1.6e5 * summary(tmp_path / "py")["width"], rel=1e-12)


def test_controls_from_a_callback_act_on_the_next_steps(packing_200, tmp_path):
    sim = polydem.Shear(tmp_path / "py", packing=packing_200, **SHORT)
    sim.run(strain=0.01)
    held = {}

    def stop_walls(view):
        if "strain" not in held:
            view.set_wall_velocity("top", 0.0)
            view.set_wall_velocity("bottom", 0.0)
            view.normal_force = 2.0 * view.normal_force
            held["strain"] = view.strain
            held["view"] = view

    sim.every(100, stop_walls)
    sim.run(steps=2000)
    # With both walls at rest in x the strain (their relative x displacement over h0) cannot move.
    assert sim.strain == held["strain"]
    assert sim.walls()["top"]["x"] == {"mode": "velocity", "velocity": 0.0}
    assert sim.walls()["top"]["y"]["force"] == -sim.normal_force
    with pytest.raises(RuntimeError, match="callback that has returned"):
        held["view"].grains()
    with pytest.raises(ValueError, match="the shear cell's walls are `top` and `bottom`"):
        sim.set_wall_velocity("left", 0.1)
    sim.friction = 0.25
    assert sim.friction == 0.25


def test_a_failing_callback_stops_the_run_with_its_checkpoint(cli, packing_200, tmp_path):
    sim = polydem.Shear(tmp_path / "py", packing=packing_200, **SHORT)

    def fail(view):
        if view.strain > 0.02:
            raise ArithmeticError("stop here")

    sim.every(100, fail)
    with pytest.raises(ArithmeticError, match="stop here"):
        sim.run()
    assert summary(tmp_path / "py")["ending"] == "interrupted"
    sim.close()
    resumed = polydem.Shear.resume(tmp_path / "py")
    assert resumed.run()["ending"] == "completed"
    assert cli_run(cli, packing_200, tmp_path / "cli", "--strain", "0.05", "--threads", "1").returncode == 0
    assert resumed.state_hash() == summary(tmp_path / "cli")["state_hash"]


def test_ctrl_c_raises_keyboard_interrupt_after_the_checkpoint(packing_200, tmp_path):
    out = tmp_path / "py"
    script = (
        "import polydem, sys\n"
        f"sim = polydem.Shear({str(out)!r}, packing={str(packing_200)!r}, strain=50.0, threads=1)\n"
        "sim.every(100, lambda v: print(v.step, flush=True))\n"
        "try:\n    sim.run()\nexcept KeyboardInterrupt:\n    print('KeyboardInterrupt', flush=True); sys.exit(7)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip().isdigit(), "the run reached the shear phase"
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=120)
    assert child.returncode == 7 and "KeyboardInterrupt" in rest
    assert (out / "checkpoint.cbor").is_file()
    assert summary(out)["ending"] == "interrupted"


def test_load_run_gives_the_summary_statistics(cli, packing_200, tmp_path):
    assert cli_run(cli, packing_200, tmp_path / "cli", "--strain", "0.05", "--threads", "1").returncode == 0
    run = polydem.load_run(tmp_path / "cli")
    s = summary(tmp_path / "cli")
    assert len(run.series) == s["samples"]
    assert run.series.attrs["units"]["friction"].startswith("F_s/F_n") or run.series.attrs["units"]["friction"]
    # The shortest-text floats read back exactly, so the Rust statistics repeat summary.json's bits.
    for key, stats in run.steady_state().items():
        expect = s["steady_state"][key]
        assert stats["samples"] == expect["samples"], key
        for k in ("mean", "error"):
            a, b = stats[k], expect[k]
            assert (a == b) or (a != a and b is None), (key, k, a, b)
    assert run.layers is not None and {"y_rel", "v_x"} <= set(run.layers.columns)
    assert run.profile is not None and run.contacts("end") is not None
    assert run.config["strain"] == 0.05


def test_parquet_snapshots_sum_back_to_the_run_stress(packing_200, tmp_path):
    pytest.importorskip("pyarrow")
    sim = polydem.Shear(tmp_path / "py", packing=packing_200, snapshots_every=2000, **SHORT)
    sim.run()
    run = polydem.load_run(tmp_path / "py")
    steps = run.snapshot_steps
    assert len(steps) >= 4
    series = run.series.set_index("step")
    for step in steps:
        grains, c = run.snapshot(step)
        assert len(grains) == 200 and grains.attrs["units"]["x"].startswith("m")
        # Rothenburg–Selvadurai: (1/V) Σ l ⊗ f between free grains, −(x_c − x_p) ⊗ f_{c→p}
        # for the free grain p of a wall contact; f on j = f_n n + f_t (n_y, −n_x).
        n = np.c_[c.normal_x, c.normal_y]
        f = c.force_normal.to_numpy()[:, None] * n + c.force_tangential.to_numpy()[:, None] * np.c_[n[:, 1], -n[:, 0]]
        xc = np.c_[c.point_x, c.point_y]
        xi, xj = np.c_[c.x_i, c.y_i], np.c_[c.x_j, c.y_j]
        free = ~c.wall_i & ~c.wall_j
        wall_i, wall_j = c.wall_i & ~c.wall_j, c.wall_j & ~c.wall_i
        sigma = (np.einsum("ci,cj->ij", (xj - xi)[free], f[free])
                 - np.einsum("ci,cj->ij", (xc - xj)[wall_i], f[wall_i])
                 + np.einsum("ci,cj->ij", (xc - xi)[wall_j], f[wall_j])) / c.attrs["stress_area"]
        row = series.loc[step]
        expect = np.array([[row.stress_xx, row.stress_xy], [row.stress_yx, row.stress_yy]])
        assert c.attrs["strain"] == row.strain
        assert np.abs(sigma - expect).max() <= 1e-12 * np.abs(expect).max(), (step, sigma, expect)


def test_biaxial_in_python_equals_the_rust_example(cli, tmp_path):
    # examples/biaxial.rs, built beside the CLI, against examples/python/biaxial.py, on the
    # 64-grain packing of the Rust tests' fixtures.
    root = Path(__file__).resolve().parents[2]
    packing = root / "tests" / "fixtures" / "packing-64.json"
    rust = Path(cli).parent / "examples" / "biaxial"
    if not rust.exists():
        pytest.skip(f"{rust}: build the examples (cargo build --release --all-targets)")
    done = subprocess.run([str(rust), str(packing), str(tmp_path / "rust.csv")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    sys.path.insert(0, str(root / "examples" / "python"))
    import biaxial

    consolidated, compressed = biaxial.biaxial(polydem.Packing.read(packing), tmp_path / "py.csv")
    assert (consolidated, compressed) == ("reached", "reached")
    import pandas as pd

    a, b = pd.read_csv(tmp_path / "rust.csv"), pd.read_csv(tmp_path / "py.csv")
    columns = ["step", "eps_a", "eps_v", "sigma_1", "sigma_3", "q", "p_sides", "p_ends"]
    assert len(a) == len(b) > 10 and a["eps_a"].iloc[-1] >= 0.10
    # The same steps, the same physics: every number equal to the bit.
    assert (a[columns].to_numpy() == b[columns].to_numpy()).all()
    # Under axial compression σ_1 > σ_3, and the side servo holds p on average (its
    # excursions with 64 grains reach ±20 %).
    loaded = b[b["eps_a"] > 0.01]
    assert (loaded["q"] > 0).all() and abs(loaded["p_sides"].mean() / 1.6e5 - 1) < 0.02


def test_bad_drives_are_refused_by_name():
    packing = polydem.Packing.read(Path(__file__).resolve().parents[2] / "tests" / "fixtures" / "packing-64.json")
    with pytest.raises(ValueError, match=r'give \("velocity", v\), \("force", F\) or \("stress", sigma, relax_speed\)'):
        polydem.WallBox(packing, sides=("stres", 1.0), ends=polydem.velocity(0.0))
    with pytest.raises(ValueError, match="must be positive"):
        polydem.WallBox(packing, sides=polydem.stress(-1.0), ends=polydem.velocity(0.0))
    box = polydem.WallBox(packing, sides=polydem.velocity(0.0), ends=polydem.velocity(0.0))
    with pytest.raises(ValueError, match="the pairs are `sides`"):
        box.drive("top", polydem.velocity(0.1))
    box.run(10)
    assert box.clock()["step"] == 10


def test_ctrl_c_stops_a_compression_with_keyboard_interrupt():
    script = (
        "import polydem, sys, time\n"
        "print('start', flush=True); t = time.time()\n"
        "try:\n    polydem.generate(particles=1500, seed=5)\n"
        "except KeyboardInterrupt:\n    print('KeyboardInterrupt after', round(time.time() - t, 1), flush=True); sys.exit(7)\n"
    )
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    assert child.stdout.readline().strip() == "start"
    time.sleep(3.0)
    child.send_signal(signal.SIGINT)
    rest, _ = child.communicate(timeout=60)
    assert child.returncode == 7 and "KeyboardInterrupt after" in rest, rest


def test_a_branch_equals_the_cli_branch(cli, packing_200, tmp_path):
    assert cli_run(cli, packing_200, tmp_path / "source", "--strain", "0.02", "--threads", "1").returncode == 0
    flags = ["--strain", "0.04", "--friction", "0.3"]
    done = subprocess.run([cli, "shear", "--from", str(tmp_path / "source"), "--out", str(tmp_path / "cli"),
                           "--quiet", *flags], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    sim = polydem.Shear.branch(tmp_path / "source", tmp_path / "py", strain=0.04, friction=0.3)
    assert sim.config["steady_from"] == 0.02 and sim.friction == 0.3
    assert sim.run()["ending"] == "completed"
    assert sim.state_hash() == summary(tmp_path / "cli")["state_hash"]
    with pytest.raises(ValueError, match="aspect"):
        polydem.Shear.branch(tmp_path / "source", tmp_path / "bad", aspect=2.0)
