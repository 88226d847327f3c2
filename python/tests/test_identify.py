"""identify from Python: the report as a dict, equal to the command line's report.json
on the same model and data."""

import json

import gearflex


def test_identify_report_equals_the_clis(tmp_path, root, cli):
    model = root / "models" / "identify_demo.toml"
    data = tmp_path / "none.csv"
    cli("identify", "--model", model, "--data", data, "--synthesize", "none", "--duration-s", "1.0")
    cli("identify", "--model", model, "--data", data, "--report", tmp_path / "cli", "--quiet")
    want = json.loads((tmp_path / "cli" / "report.json").read_text())
    events = []
    got = gearflex.identify(gearflex.Model.load(model), data, progress=lambda *e: events.append(e))
    for key in ("channels", "nrmse_before", "nrmse_after", "calibrated", "effects", "simulations"):
        assert got[key] == want[key], key
    # no undeclared effect in these data: nothing is added
    assert got["effects"] == []
    assert events, "no progress reported"
