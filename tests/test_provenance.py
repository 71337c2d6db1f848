"""Code provenance per stored result (issue 25 item 5): recorded by the worker, shown by status, checked on resume.

Real campaigns of the tiny preset into real SQLite stores; "other code" is a store whose rows were written by
another version (their provenance rewritten in the file, as another checkout would have left it).
"""

from __future__ import annotations

import json
import shutil
import sqlite3
import warnings
from pathlib import Path

import pytest
from typer.testing import CliRunner

from tailmorph.campaign import load_spec, run_campaign
from tailmorph.campaign.store import Store
from tailmorph.cli import app
from tailmorph.provenance import MixedCodeError, code_provenance, same_code, sources_fingerprint

pytestmark = pytest.mark.slow
OLD = Path(__file__).parent / "data" / "store_f6e2f8f.sqlite"


@pytest.fixture(scope="module")
def tiny_store(tmp_path_factory):
    path = tmp_path_factory.mktemp("prov") / "tiny.sqlite"
    spec = load_spec("tiny")
    spec = spec.with_(configurations=spec.configurations[:1])  # uniform-1 on 2 targets
    run_campaign(spec, path, workers=1, progress=False)
    return spec, path


def test_every_result_records_the_code_that_solved_it(tiny_store):
    spec, path = tiny_store
    with Store.open(path) as st:
        mix = st.code_mix()
        record = st.record("uniform-1", int(spec.targets[0].target_id))
    assert len(mix) == 1 and mix[0][1] == 2
    assert same_code(mix[0][0], code_provenance())  # the workers ran this code (the commit may move in a checkout)
    assert record.code == mix[0][0] and record.peak_memory_mb > 0
    out = CliRunner().invoke(app, ["campaign", "status", "--store", str(path)]).output
    assert "code that solved the stored results" in out and mix[0][0]["sources"] in out


def test_resuming_under_other_code_warns_and_strict_refuses(tiny_store, tmp_path):
    spec, path = tiny_store
    copy = tmp_path / "other.sqlite"
    shutil.copy(path, copy)
    other = {**code_provenance(), "version": "0.0.9", "sources": "0" * 16}
    with sqlite3.connect(copy) as con:
        con.execute("UPDATE tasks SET code_json = ? WHERE target = ?", (json.dumps(other), int(spec.targets[0].target_id)))
        con.execute("UPDATE tasks SET state = 'pending' WHERE target = ?", (int(spec.targets[1].target_id),))
        con.execute("DELETE FROM starts WHERE target = ?", (int(spec.targets[1].target_id),))
        con.execute("DELETE FROM trajectories WHERE target = ?", (int(spec.targets[1].target_id),))
    assert not same_code(other, code_provenance())
    with pytest.raises(MixedCodeError, match="refusing to resume with --strict"):
        run_campaign(spec, copy, workers=1, progress=False, strict=True)
    with pytest.warns(UserWarning, match="1 stored result\\(s\\) were solved by tailmorph 0.0.9"):
        summary = run_campaign(spec, copy, workers=1, progress=False)
    assert summary.ran == 1
    with Store.open(copy) as st:
        assert sorted(n for _, n in st.code_mix()) == [1, 1]  # each result keeps its own provenance
    # nothing left to add: no mix to warn about
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_campaign(spec, copy, workers=1, progress=False)


def test_a_store_from_before_provenance_shows_its_results_as_unrecorded():
    with Store.open(OLD) as st:
        assert st.code_mix() == [(None, 2)]
    res = CliRunner().invoke(app, ["campaign", "status", "--store", str(OLD)])
    assert res.exit_code == 0 and "unrecorded" in res.output
