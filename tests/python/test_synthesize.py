"""headmotion.synthesize against `headmotion synth` on a real recording: the same poses bit for
bit (from a file, from its samples, mono and stereo, with the CLI's options), and several
threads synthesising at once."""

import json
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import headmotion
from conftest import read_wav, run_cli, write_wav


def test_a_file_gives_the_cli_motion_bit_for_bit(speech, db, tmp_path):
    cli_json, cli_explain = tmp_path / "cli.json", tmp_path / "cli.explain.json"
    # The database named as the module found it: the explanation records its path.
    run_cli("synth", speech, "--db", db.path, "-o", cli_json, "--explain", cli_explain)
    motion = headmotion.synthesize(speech)

    assert motion.to_bytes("json") == cli_json.read_bytes()
    motion.write(tmp_path / "module.json")
    assert (tmp_path / "module.json").read_bytes() == cli_json.read_bytes()
    assert motion.explanation == json.loads(cli_explain.read_text())
    # The arrays are the file's numbers (motion JSON round-trips doubles exactly).
    cli = headmotion.import_motion(cli_json)
    for name in ("times", "quaternions", "euler_deg", "translation_m"):
        assert np.array_equal(getattr(motion, name), getattr(cli, name)), name


def test_the_motion_covers_the_audio_at_the_frame_rate(speech):
    motion = headmotion.synthesize(speech)
    assert len(motion) == 300  # round(10.0078 s * 30 fps)
    assert motion.fps == 30.0 and motion.start_time_s == 0.0
    assert motion.duration_s == pytest.approx(10.0)
    assert motion.quaternions.shape == (300, 4) and motion.quaternions.dtype == np.float64
    assert motion.euler_deg.shape == (300, 3) and motion.translation_m.shape == (300, 3)
    assert motion.valid is None and motion.warnings == []
    assert np.array_equal(motion.times, np.arange(300) / 30.0)
    assert np.allclose(np.linalg.norm(motion.quaternions, axis=1), 1.0, atol=1e-9)
    # Translations sit on the neck joint, as the files written hold them.
    assert abs(np.median(motion.translation_m[:, 1]) - headmotion.NECK_OFFSET_M) < 0.05
    # The head moves: degrees, not nothing and not wild.
    spread = motion.euler_deg.max(axis=0) - motion.euler_deg.min(axis=0)
    assert (spread > 1.0).all() and (spread < 90.0).all()
    assert motion.explanation["segments"]


@pytest.mark.parametrize(
    "cli_options, options",
    [
        (["--fps", "60", "--seed", "5"], {"fps": 60, "seed": 5}),
        (["--intensity", "0.5", "--no-translation"], {"intensity": 0.5, "translation": False}),
        (["--still"], {"still": True}),
    ],
    ids=["fps-seed", "intensity-no-translation", "still"],
)
def test_options_give_the_cli_motion(speech, tmp_path, cli_options, options):
    run_cli("synth", speech, "-o", tmp_path / "cli.csv", *cli_options)
    motion = headmotion.synthesize(speech, **options)
    assert motion.to_bytes("csv") == (tmp_path / "cli.csv").read_bytes()
    if not options.get("translation", True):
        assert motion.translation_m is None


def test_bvh_and_glb_are_the_cli_files(speech, tmp_path):
    run_cli("synth", speech, "-o", tmp_path / "cli.bvh", "--rotation-order", "ZXY",
            "--joint", "Head", "--parent", "Neck")
    run_cli("synth", speech, "-o", tmp_path / "cli.glb")
    motion = headmotion.synthesize(speech)
    motion.write(tmp_path / "module.bvh", rotation_order="ZXY", joint="Head", parent="Neck")
    assert (tmp_path / "module.bvh").read_bytes() == (tmp_path / "cli.bvh").read_bytes()
    assert motion.to_bytes("glb") == (tmp_path / "cli.glb").read_bytes()


def test_samples_give_the_motion_of_their_file(speech, speech_samples):
    samples, rate = speech_samples
    from_file = headmotion.synthesize(speech)
    for array in (samples, samples.astype(np.float64)):
        motion = headmotion.synthesize(array, rate)
        assert np.array_equal(motion.quaternions, from_file.quaternions)
        assert np.array_equal(motion.translation_m, from_file.translation_m)
        assert np.array_equal(motion.euler_deg, from_file.euler_deg)


def test_a_stereo_array_gives_the_motion_of_the_stereo_file(speech_samples, tmp_path):
    samples, rate = speech_samples
    stereo = np.stack([samples, np.roll(samples, 80) * np.float32(0.5)], axis=1)
    stereo = np.round(stereo * 32768) / np.float32(32768)  # On the 16-bit grid.
    write_wav(tmp_path / "stereo.wav", stereo, rate)
    decoded, _ = read_wav(str(tmp_path / "stereo.wav"))
    assert np.array_equal(decoded, stereo.astype(np.float32))
    run_cli("synth", tmp_path / "stereo.wav", "-o", tmp_path / "cli.csv")
    motion = headmotion.synthesize(np.ascontiguousarray(stereo, dtype=np.float32), rate)
    assert motion.to_bytes("csv") == (tmp_path / "cli.csv").read_bytes()


def test_tunable_parameters_by_name(speech):
    assert "path.repeat_penalty" in headmotion.TUNABLE_PARAMS
    default = headmotion.synthesize(speech)
    tuned = headmotion.synthesize(speech, params={"join.drift_time_s": 2.0, "match.candidates": 3})
    assert len(tuned) == len(default)
    assert not np.array_equal(tuned.quaternions, default.quaternions)
    assert tuned.explanation["parameters"]["match"]["candidates"] == 3
    with pytest.raises(headmotion.InvalidArgumentError, match="no.such"):
        headmotion.synthesize(speech, params={"no.such": 1.0})
    with pytest.raises(headmotion.InvalidArgumentError, match="match.candidates"):
        headmotion.synthesize(speech, params={"match.candidates": 0})
    with pytest.raises(headmotion.InvalidArgumentError, match="output.fps"):
        headmotion.synthesize(speech, params={"output.fps": 60})  # Not tunable: use fps=.


def test_seeds_give_other_motion_and_the_same_seed_the_same(speech):
    best, variant, again = (headmotion.synthesize(speech, seed=s) for s in (0, 11, 11))
    assert not np.array_equal(best.quaternions, variant.quaternions)
    assert np.array_equal(variant.quaternions, again.quaternions)


def test_threads_synthesise_at_once(speech, db):
    seeds = [0, 1, 2, 3]
    serial = {s: headmotion.synthesize(speech, seed=s, db=db) for s in seeds}
    with ThreadPoolExecutor(max_workers=4) as pool:
        parallel = list(pool.map(lambda s: (s, headmotion.synthesize(speech, seed=s, db=db)),
                                 seeds * 2))
    for seed, motion in parallel:
        assert np.array_equal(motion.quaternions, serial[seed].quaternions)
        assert np.array_equal(motion.translation_m, serial[seed].translation_m)


def test_the_gil_is_released_while_the_library_works(speech_samples):
    samples, rate = speech_samples
    long = np.tile(samples, 30)  # 300 s: long enough for the other thread to be seen running.
    ticks = []
    stop = threading.Event()

    def tick():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    worker = threading.Thread(target=tick)
    worker.start()
    try:
        start = time.monotonic()
        headmotion.synthesize(long, rate)
        end = time.monotonic()
    finally:
        stop.set()
        worker.join()
    # Holding the GIL, the call would let the other thread run only before it started or after
    # it ended (within a switch interval, 5 ms); released, the thread ticks throughout.
    margin = 0.02
    assert end - start > 4 * margin, "the synthesis was too short to tell"
    inside = [t for t in ticks if start + margin < t < end - margin]
    assert inside, "no other Python thread ran while the library worked"
