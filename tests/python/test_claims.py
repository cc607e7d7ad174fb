"""scripts/claims.py (the fmpy reproduction's verdicts) decides the constructed cases of
tests/data/claims_cases.json as written there; the Rust claim logic (src/experiments/claims.rs,
test `the_constructed_cases_are_decided_as_written`) decides the same file, so both masters'
reports give the same verdicts on the same inputs."""
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "scripts"))
import claims  # noqa: E402


def test_constructed_cases_are_decided_as_written():
    cases = json.loads((ROOT / "tests" / "data" / "claims_cases.json").read_text())["cases"]
    assert len(cases) == 4
    for c in cases:
        cells = c["cells"]
        search = None if cells is None else claims.gain_search(
            [{"muscles": [claims.run_of(r) for r in x["muscles"]], "torque": [claims.run_of(r) for r in x["torque"]]} for x in cells])
        got = claims.decide(claims.study_of(c["study"]), c["delay"], search)
        assert got == c["expect"], c["name"]


def test_runs_from_traces_take_the_peaks_of_both_horizons():
    t = [0.1 * k for k in range(601)]
    beta = [0.01 * x if x <= 20 else -0.01 * min(x, 50) for x in t]
    r = claims.Run.from_trace(t, beta, None, True, False)
    assert abs(r.peak_fig - 0.2) < 1e-12 and abs(r.peak_long - 0.5) < 1e-12
    assert not r.stable() and r.up_for(claims.LONG_HORIZON)
