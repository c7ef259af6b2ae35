"""The /grid view of sweep tables: xarray opens it, it equals /points reshaped,
ncdump reads the file, shards keep /points only and merge writes /grid.

Run by ctest (`grid`) with Debian's /usr/bin/python3; needs ROEOPT_BINARY and
ROEOPT_SOURCE_DIR. ROEOPT_ALL_SWEEPS=1 adds the large shipped sweeps (rephasing and
overnight maps, about a minute on 2 cores)."""
import os
import shutil
import subprocess
import tempfile
import textwrap
import unittest

import h5py
import numpy as np
import xarray as xr

BINARY = os.environ.get("ROEOPT_BINARY", "build/roeopt")
SOURCE = os.environ.get("ROEOPT_SOURCE_DIR", ".")
SMALL_SWEEPS = ["smoke.yaml", "thrust-trade-2d.yaml", "thrust-trade-3d.yaml"]
LARGE_SWEEPS = ["rephasing-map.yaml", "overnight-map.yaml"]


def run_sweep(sweep, out, *extra):
    subprocess.run([BINARY, "sweep", sweep, "--out", out, "--threads", "2", "--progress", "none", *extra],
                   check=True, stdout=subprocess.DEVNULL)


def check_grid_against_points(test, path):
    """Every /grid variable equals its /points column reshaped onto the grid."""
    with h5py.File(path, "r") as f:
        shape = tuple(int(s) for s in f["axes"].attrs["shape"].split("x"))
        points = {name: f["points"][name][()] for name in f["points"]}
        axes = {name: f["axes"][name][()] for name in f["axes"]}
        root_attrs = dict(f.attrs)
    ds = xr.open_dataset(path, engine="h5netcdf", group="grid")
    try:
        test.assertEqual(ds.attrs["Conventions"], "CF-1.8")
        for key in ("sweep_hash", "roeopt_version", "git_commit", "grid_shape"):
            value = root_attrs[key]
            test.assertEqual(ds.attrs[key], value.decode() if isinstance(value, bytes) else value)
        # Coordinates: the axis values, with units.
        for name, values in axes.items():
            test.assertIn(name, ds.coords, name)
            np.testing.assert_array_equal(ds[name].values, values)
            test.assertIn("units", ds[name].attrs)
        checked = 0
        for name, column in points.items():
            if name in axes or column.dtype.kind in "OSU":
                continue
            test.assertIn(name, ds.data_vars, name)
            var = ds[name]
            test.assertIn("units", var.attrs, name)
            test.assertIn("long_name", var.attrs, name)
            expected = column.reshape(shape + column.shape[1:])
            raw = xr.open_dataset(path, engine="h5netcdf", group="grid", mask_and_scale=False)[name].values
            np.testing.assert_array_equal(raw, expected, err_msg=name)
            # Decoded: the missing values (-1 of burn_arcs, thrust_on_at_start) become NaN.
            if var.encoding.get("_FillValue") is not None and column.dtype.kind == "i":
                np.testing.assert_array_equal(np.isnan(var.values), expected == var.encoding["_FillValue"])
            else:
                np.testing.assert_array_equal(var.values, expected, err_msg=name)
            test.assertEqual(var.dims[:len(shape)], tuple(ds[name].dims[:len(shape)]))
            checked += 1
        test.assertGreaterEqual(checked, 15)
        status = ds["status"]
        test.assertEqual(list(status.attrs["flag_values"]), [0, 1, 2])
        test.assertEqual(status.attrs["flag_meanings"], "converged infeasible failed")
        test.assertEqual(status.dtype, np.int8)
        test.assertEqual(ds["lambda0"].dims[-1], "roe_component")
    finally:
        ds.close()
    header = subprocess.run(["ncdump", "-h", path], check=True, capture_output=True, text=True).stdout
    test.assertIn("group: grid", header)
    test.assertIn("double delta_v_mps(", header)
    return shape


class GridViewTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="roeopt-grid-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_shipped_sweeps(self):
        sweeps = SMALL_SWEEPS + (LARGE_SWEEPS if os.environ.get("ROEOPT_ALL_SWEEPS") == "1" else [])
        for name in sweeps:
            with self.subTest(sweep=name):
                out = os.path.join(self.tmp, name.replace(".yaml", ".h5"))
                run_sweep(os.path.join(SOURCE, "sweeps", name), out)
                check_grid_against_points(self, out)

    def test_sel_on_linspace_coordinates(self):
        # linspace -100 .. 100 in 21: the coordinates are the tens themselves, so .sel
        # finds them by the integers a user types (10.000000000000014 raised KeyError).
        sweep = os.path.join(self.tmp, "tens.yaml")
        with open(sweep, "w") as f:
            f.write(textwrap.dedent(f"""\
                base: {os.path.join(SOURCE, "configs", "rephasing-750km.yaml")}
                axes:
                  - name: delta_a_m
                    linspace: {{start: -100, stop: 100, num: 21}}
                  - name: delta_dlambda_m
                    linspace: {{start: 0, stop: 1000, num: 11}}
                """))
        out = os.path.join(self.tmp, "tens.h5")
        run_sweep(sweep, out)
        ds = xr.open_dataset(out, engine="h5netcdf", group="grid")
        try:
            self.assertEqual(list(ds["delta_a_m"].values), [10.0 * i for i in range(-10, 11)])
            for a in (-100, -30, 10, 70, 100):
                for d in (0, 300, 700, 1000):
                    self.assertTrue(np.isfinite(float(ds["delta_v_mps"].sel(delta_a_m=a, delta_dlambda_m=d))))
        finally:
            ds.close()

    def test_zip_axis_and_merge(self):
        # 2 x 3 (zip of thrust and max_iterations) x 2: a zip dimension is an index plus
        # one coordinate variable per zipped parameter.
        sweep = os.path.join(self.tmp, "zip.yaml")
        with open(sweep, "w") as f:
            f.write(textwrap.dedent(f"""\
                base: {os.path.abspath(os.path.join(SOURCE, "configs", "rephasing-750km.yaml"))}
                axes:
                  - name: delta_a_m
                    values: [0, 100]
                  - zip:
                      - {{name: deputy.thrust_N, values: [0.02, 0.035, 0.07]}}
                      - {{name: solver.max_iterations, values: [60, 40, 40]}}
                  - name: delta_dlambda_m
                    values: [1000, 3000]
                """))
        whole = os.path.join(self.tmp, "zip.h5")
        run_sweep(sweep, whole)
        self.assertEqual(check_grid_against_points(self, whole), (2, 3, 2))
        ds = xr.open_dataset(whole, engine="h5netcdf", group="grid")
        self.assertEqual(ds["delta_v_mps"].dims, ("delta_a_m", "zip1", "delta_dlambda_m"))
        self.assertEqual(ds["deputy.thrust_N"].dims, ("zip1",))
        self.assertIn("deputy.thrust_N", ds["delta_v_mps"].coords)
        np.testing.assert_array_equal(ds["solver.max_iterations"].values, [60, 40, 40])
        dv = ds["delta_v_mps"].sel(delta_a_m=100, delta_dlambda_m=3000).values
        ds.close()
        with h5py.File(whole, "r") as f:
            ids = f["points/point_id"][()].reshape(2, 3, 2)[1, :, 1]
            np.testing.assert_array_equal(dv, f["points/delta_v_mps"][()][ids])

        # Shards: /points only; the merge has /grid, equal to the unsharded run's.
        shards = []
        for k in (1, 2):
            shard = os.path.join(self.tmp, f"zip.shard{k}.h5")
            run_sweep(sweep, shard, "--shard", f"{k}/2")
            with h5py.File(shard, "r") as f:
                self.assertNotIn("grid", f)
                self.assertIn("points", f)
            shards.append(shard)
        merged = os.path.join(self.tmp, "zip.merged.h5")
        subprocess.run([BINARY, "merge", merged, *shards], check=True, stdout=subprocess.DEVNULL)
        check_grid_against_points(self, merged)
        a = xr.open_dataset(whole, engine="h5netcdf", group="grid")
        b = xr.open_dataset(merged, engine="h5netcdf", group="grid")
        xr.testing.assert_equal(a.drop_vars(["solve_time_s"]), b.drop_vars(["solve_time_s"]))
        a.close()
        b.close()


if __name__ == "__main__":
    unittest.main()
