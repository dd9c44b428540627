"""metrics.h5: column types, the cases left out, and the atomic replacement."""

from __future__ import annotations

import json
import os
from types import SimpleNamespace

import h5py
import numpy as np
import pandas as pd
import pytest

from slitflow.io.h5.metrics import write_metrics_h5
from slitflow.metrics.config import DEFAULT


def _results():
    series = pd.DataFrame({"time": [0.0, 0.1, 0.2], "fx": [0.0, 5.0, 2.5], "other": [1, 2, 3]})
    return {"a": SimpleNamespace(ok=True, arch=None, series=series),
            "b": SimpleNamespace(ok=False, arch=None, series=series)}


def test_tables_and_cases(tmp_path):
    metrics = pd.DataFrame({"case": ["a", "b"], "F_max_N": [1.5, None],
                            "jammed": [True, False], "flags": ["", "bad bytes \u00e9"],
                            "n": [3, 4], "mixed": [1.0, "x"]})
    out = tmp_path / "metrics.h5"
    write_metrics_h5(out, metrics, metrics.iloc[:0], _results(), DEFAULT)
    with h5py.File(out) as h5:
        assert h5.attrs["format"] == "slitflow-metrics" and h5.attrs["version"] == 1
        assert json.loads(h5.attrs["config"]) == DEFAULT.to_dict()
        m = h5["metrics"]
        assert m["F_max_N"].dtype == np.float64 and np.isnan(m["F_max_N"][1])
        assert m["n"][...].tolist() == [3.0, 4.0]
        assert m["jammed"].asstr()[...].tolist() == ["True", "False"]
        assert m["flags"].asstr()[1] == "bad bytes \u00e9"
        assert m["mixed"].asstr()[...].tolist() == ["1.0", "x"]
        assert set(h5["cases"]) == {"a"}, "a case that was not computed is left out"
        assert set(h5["cases/a"]) == {"series"}
        assert set(h5["cases/a/series"]) == {"time", "fx"}
    assert oct(os.stat(out).st_mode & 0o777) == oct(0o666 & ~_umask())


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_failed_write_leaves_the_old_file(tmp_path):
    out = tmp_path / "metrics.h5"
    good = pd.DataFrame({"case": ["a"], "F_max_N": [1.0]})
    write_metrics_h5(out, good, good.iloc[:0], {}, DEFAULT)
    before = out.read_bytes()
    broken = {"a": SimpleNamespace(ok=True, arch=None, series=None)}  # 'in None' raises
    with pytest.raises(TypeError):
        write_metrics_h5(out, good, good.iloc[:0], broken, DEFAULT)
    assert out.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["metrics.h5"]
