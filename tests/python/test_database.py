"""headmotion.Database: the built-in database, opening, building, against `headmotion db`."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import headmotion
from conftest import one_take_manifest, run_cli


def test_the_built_in_database_is_beside_the_module(db):
    assert os.path.dirname(db.path) == os.path.dirname(headmotion.__file__)
    assert db.take_count > 0 and db.segment_count > db.phrase_count > 0
    assert db.frame_rate_hz == pytest.approx(120.0)
    assert any(t.endswith("~mirror") for t in db.take_ids)
    assert db.notes == [] and "takes" in repr(db)
    assert headmotion.Database.default() is db  # Opened once per process.


def test_info_is_the_cli_summary(db):
    assert db.info() == json.loads(run_cli("db", "info", db.path, "--json"))
    assert headmotion.Database.load(db.path).info() == db.info()


def test_building_gives_the_cli_file(tmp_path, speech):
    manifest = one_take_manifest(tmp_path / "manifest.json")
    run_cli("db", "build", manifest, "-o", tmp_path / "cli.hmdb", "--quiet")
    built = headmotion.Database.build(manifest, tmp_path / "module.hmdb")
    assert (tmp_path / "module.hmdb").read_bytes() == (tmp_path / "cli.hmdb").read_bytes()
    assert built.path == str(tmp_path / "module.hmdb") and built.take_ids == ["feifeili",
                                                                             "feifeili~mirror"]
    in_memory = headmotion.Database.build(manifest, mirror=False)
    assert in_memory.path == "" and in_memory.take_count == 1
    assert 2 * in_memory.segment_count == built.segment_count
    # Synthesis with it is the CLI's with --db.
    run_cli("synth", speech, "--db", tmp_path / "cli.hmdb", "-o", tmp_path / "cli.csv")
    motion = headmotion.synthesize(speech, db=built)
    assert motion.to_bytes("csv") == (tmp_path / "cli.csv").read_bytes()
    with pytest.raises(headmotion.Error):
        headmotion.Database.build(manifest, exclude=["feifeili"])
    with pytest.raises(headmotion.InvalidArgumentError, match="manifest"):
        headmotion.Database.build(manifest, manifest)  # The output would overwrite an input.


def test_bad_files_raise_with_the_file_named(tmp_path, speech, db):
    with pytest.raises(headmotion.NotFoundError) as error:
        headmotion.Database.load(tmp_path / "none.hmdb")
    assert error.value.file == str(tmp_path / "none.hmdb") and error.value.code == "not found"
    with pytest.raises(headmotion.FormatError) as error:
        headmotion.Database.load(speech)
    assert error.value.file == speech and error.value.reason
    image = bytearray(open(db.path, "rb").read())
    image[len(image) // 2] ^= 0x40
    (tmp_path / "flipped.hmdb").write_bytes(bytes(image))
    with pytest.raises(headmotion.CorruptError, match="flipped.hmdb"):
        headmotion.Database.load(tmp_path / "flipped.hmdb")
    (tmp_path / "short.hmdb").write_bytes(bytes(image[:1000]))
    with pytest.raises((headmotion.FormatError, headmotion.CorruptError)):
        headmotion.Database.load(tmp_path / "short.hmdb")
    with pytest.raises(headmotion.NotFoundError):
        headmotion.Database.build(tmp_path / "none.json")
    with pytest.raises(TypeError):
        headmotion.Database()


def test_headmotion_db_selects_the_default(tmp_path):
    """In a fresh interpreter, as the default is opened once per process."""
    code = ("import headmotion\n"
            "try:\n    headmotion.Database.default()\n"
            "except headmotion.NotFoundError as e:\n    print('refused:', e)\n")
    env = dict(os.environ, HEADMOTION_DB=str(tmp_path / "none.hmdb"))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "refused:" in out.stdout and "HEADMOTION_DB" in out.stdout
