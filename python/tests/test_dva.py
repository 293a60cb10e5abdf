"""python/dva against the dva command's own output (an independent route
through the CLI's parsing and printing) and against identities."""
import csv
import io
import json
import math
import os

import numpy
import pytest

import dva
from conftest import DESIGN, DUAL

BETA = "absorbers.absorber1.pendulum.beta"


def test_library_is_the_one_asked_for():
    want = os.environ.get("DVA_LIBRARY")
    if want:
        assert dva.library_path == want


def test_analyze_is_the_cli_json(run_dva):
    p = dva.Problem.load(DUAL)
    assert p.analyze() == json.loads(
        run_dva("analyze", "--json", DUAL))


def test_set_is_the_cli_set(run_dva):
    p = dva.Problem.load(DUAL)
    before = p.analyze()
    p.set(BETA, 0.002)
    got = p.analyze()
    want = json.loads(
        run_dva("analyze", "--json", DUAL, "--set", BETA + "=0.002"))
    assert got == want
    assert got != before
    assert p.overrides == {BETA: 0.002}


def test_infinite_life_is_not_not_applicable():
    """Issue 12: an infinite life is "infinite", not the null of a figure that
    does not apply (a pendulum-form absorber has no beam)."""
    beam = os.path.join(os.path.dirname(DUAL), "gebai2016-physical-dual.cfg")
    # a thinner beam bends to the same swing at a lower clamp stress
    p = dva.Problem.load(beam).set("absorbers.absorber2.beam.thickness", 0.0001)
    a = p.analyze()["absorbers"][1]
    assert a["fatigue_sf"] > 1
    assert a["life_hours"] == "infinite"
    assert dva.real(a["life_hours"]) == math.inf
    pend = dva.Problem.load(DUAL).analyze()["absorbers"][0]
    assert pend["life_hours"] is None
    assert math.isnan(dva.real(pend["life_hours"]))
    assert dva.real(2) == 2.0 and dva.real("-infinite") == -math.inf
    with pytest.raises(TypeError):
        dva.real("abc")


def test_set_takes_numpy_numbers():
    a = dva.Problem.load(DUAL).set(BETA, numpy.float64(0.002)).analyze()
    b = dva.Problem.load(DUAL).set(BETA, "0.002").analyze()
    assert a == b
    with pytest.raises(TypeError):
        dva.Problem.load(DUAL).set(BETA, True)


def test_reduction_is_eq39():
    """reduction = 100 (1 - controlled / uncontrolled), Gebai 2016 eq. 39."""
    for j in dva.Problem.load(DUAL).analyze()["joints"]:
        want = 100.0 * (1.0 - j["controlled_peak_deg"] / j["uncontrolled_peak_deg"])
        assert j["reduction_pct"] == pytest.approx(want, rel=1e-12)


def test_bad_value_is_input_error_and_changes_nothing():
    p = dva.Problem.load(DUAL)
    before = p.analyze()
    with pytest.raises(dva.InputError) as e:
        p.set(BETA, -1.0)
    assert e.value.status == 2
    assert "beta" in e.value.message and "found" in e.value.message
    assert p.analyze() == before and p.overrides == {}


def test_unknown_key_and_missing_file():
    with pytest.raises(dva.InputError):
        dva.Problem.load(DUAL).set("absorbers.absorber1.nonsense", 1)
    with pytest.raises(dva.InputError) as e:
        dva.Problem.load(os.path.join(os.path.dirname(DUAL), "no-such.cfg"))
    assert "no-such.cfg" in str(e.value)
    assert issubclass(dva.InputError, dva.Error)
    assert issubclass(dva.ComputeError, dva.Error)


def test_frf_is_the_cli_csv(run_dva):
    p = dva.Problem.load(DUAL)
    f, resp = p.frf(numpy.linspace(1, 15, 29))
    rows = list(csv.DictReader(io.StringIO(
        run_dva("frf", DUAL, "--from", "1", "--to", "15", "--points", "29"))))
    assert len(rows) == f.size
    assert set(resp) == set(rows[0]) - {"frequency_hz"}
    for k, row in enumerate(rows):
        assert float(row["frequency_hz"]) == pytest.approx(f[k], rel=1e-15)
        for col, values in resp.items():
            assert values[k] == pytest.approx(float(row[col]), rel=1e-13)


def test_frf_reciprocity():
    """Maxwell-Betti: the receptance matrix is symmetric, so the elbow's
    response to a moment at the wrist is the wrist's to one at the elbow."""
    p = dva.Problem.load(DUAL)
    f = numpy.linspace(1, 15, 15)
    _, at_wrist = p.frf(f, inputs=["wrist"])
    _, at_elbow = p.frf(f, inputs=["elbow"])
    for kind in ("arm", "controlled"):
        numpy.testing.assert_allclose(at_wrist["elbow_%s_deg" % kind],
                                      at_elbow["wrist_%s_deg" % kind],
                                      rtol=1e-9)
    with pytest.raises(dva.InputError):
        p.frf(f, inputs=["knee"])


def test_optimize_is_optimum_json(run_dva, tmp_path):
    """Two starts; 1 thread here, 2 in the CLI (identical for any count)."""
    p = dva.Problem.load(DESIGN)
    p.set("optimize.starts", 2)
    got = p.optimize(threads=1)
    run_dva("optimize", DESIGN, "--set", "optimize.starts=2", "--threads",
            "2", "--quiet", "-o", str(tmp_path))
    want = json.loads((tmp_path / "optimum.json").read_text())
    assert math.isfinite(got["seconds"])
    got.pop("seconds"), want.pop("seconds")
    assert got == want
    assert got["starts"] == 2
    # under the closed-form stiffness only beam lengths can be left free
    free = [v["key"] for v in got["best"]["variables"] if v["free_range"]]
    assert free and set(free) == {"beam.length"}


def test_optimize_needs_a_block():
    with pytest.raises(dva.InputError):
        dva.Problem.load(DUAL).optimize()
