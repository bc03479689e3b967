"""The study scripts of models/studies/ still run as files at the size of the documentation gallery.

Each script runs the way ``python docs/gallery.py`` runs it (``python models/studies/NAME.py ARGS`` from an
empty folder) and must exit 0 and draw the figures the committed gallery shows (docs/gallery/NAME/run.json):
a script that breaks, or stops drawing a figure, fails here. This is an example run, not a physics check; the
numbers behind the figures are tested in the tests of the reduced models and the write-ups' own tests.
"""

import importlib.util
import json
import sys

import pytest
from helpers import REPO

ROOT = REPO   # the checkout (models/, docs/)
_spec = importlib.util.spec_from_file_location("docs_gallery", ROOT / "docs" / "gallery.py")
gallery = importlib.util.module_from_spec(_spec)
sys.modules[_spec.name] = gallery          # dataclasses look their module up there
_spec.loader.exec_module(gallery)


@pytest.mark.slow
@pytest.mark.parametrize("script", gallery.SCRIPTS, ids=lambda s: s.name)
def test_study_script_runs_at_gallery_size(script, tmp_path):
    run = gallery.run_script(script, tmp_path)
    assert run.returncode == 0, run.output[-2000:]
    record = ROOT / "docs" / "gallery" / script.name / "run.json"
    expected = json.loads(record.read_text(encoding="utf-8"))["figures"] if record.exists() else []
    assert sorted(f.name for f in run.figures) == sorted(expected)


def test_every_study_script_is_in_the_gallery():
    """A new script in models/studies/ gets a gallery entry (helpers without a __main__ block excepted)."""
    scripts = {p.stem for p in (ROOT / "models" / "studies").glob("*.py")
               if "__main__" in p.read_text(encoding="utf-8")}
    assert scripts == {s.name for s in gallery.SCRIPTS}
