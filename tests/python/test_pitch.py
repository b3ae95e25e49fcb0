"""headmotion.pitch against `headmotion pitch` on a real recording."""

import numpy as np
import pytest

import headmotion
from conftest import run_cli


def test_a_file_gives_the_cli_track(speech, tmp_path):
    run_cli("pitch", speech, "-o", tmp_path / "cli.csv")
    track = headmotion.pitch(speech)
    track.write(tmp_path / "module.csv")
    assert (tmp_path / "module.csv").read_bytes() == (tmp_path / "cli.csv").read_bytes()
    # The CSV rounds; the arrays are the track's own values.
    cli = np.loadtxt(tmp_path / "cli.csv", delimiter=",", skiprows=1)
    for k, name in enumerate(("time_s", "f0_hz", "strength", "intensity_db")):
        assert np.allclose(getattr(track, name), cli[:, k], rtol=1e-5, atol=1e-6), name
    assert len(track) == len(cli) and track.sample_rate == 16000
    assert track.duration_s == pytest.approx(10.0078125)
    voiced = track.f0_hz[track.f0_hz > 0]
    assert voiced.size > 200 and 75 <= voiced.min() and voiced.max() <= 600
    assert 75 <= track.search_floor_hz < track.search_ceiling_hz <= 600


def test_options_give_the_cli_track(speech, tmp_path):
    run_cli("pitch", speech, "-o", tmp_path / "cli.json", "--format", "json", "--floor", "100",
            "--ceiling", "400", "--single-pass", "--time-step", "0.01", "--octave-cost", "0.02")
    track = headmotion.pitch(speech, floor_hz=100, ceiling_hz=400, single_pass=True,
                             time_step_s=0.01, octave_cost=0.02)
    track.write(tmp_path / "module.json")
    assert (tmp_path / "module.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert track.search_floor_hz == 100 and track.search_ceiling_hz == 400


def test_samples_give_the_track_of_their_file(speech, speech_samples, tmp_path):
    samples, rate = speech_samples
    from_file, from_samples = headmotion.pitch(speech), headmotion.pitch(samples, rate)
    for name in ("time_s", "f0_hz", "strength", "intensity_db"):
        assert np.array_equal(getattr(from_file, name), getattr(from_samples, name)), name
    from_samples.write(tmp_path / "praat.PitchTier")
    text = (tmp_path / "praat.PitchTier").read_text()
    assert text.startswith('File type = "ooTextFile"') and "PitchTier" in text


def test_bad_options(speech, tmp_path):
    with pytest.raises(TypeError, match="flor_hz"):
        headmotion.pitch(speech, flor_hz=60)
    with pytest.raises(headmotion.InvalidArgumentError, match="floor"):
        headmotion.pitch(speech, floor_hz=700)
    with pytest.raises(headmotion.InvalidArgumentError, match="NaN"):
        headmotion.pitch(speech, ceiling_hz=float("nan"))
    with pytest.raises(headmotion.DataError, match="too low for a pitch ceiling"):
        headmotion.pitch(np.zeros(8000, np.float32), 1000)
    track = headmotion.pitch(speech, time_step_s=0.05)
    with pytest.raises(headmotion.InvalidArgumentError, match="PitchTier"):
        track.write(tmp_path / "pitch.txt")
    with pytest.raises(headmotion.InvalidArgumentError, match="xml"):
        track.write(tmp_path / "pitch.csv", format="xml")
