"""Shared fixtures of the Python package's tests (tests/python, run by CTest through pytest).

CTest sets PYTHONPATH to the package in the build tree, HEADMOTION_CLI to the headmotion binary
and HEADMOTION_SHARED_DIR to the reference data; tests on real recordings skip when the data is
absent. Run one file by hand with the same environment, e.g.
    ctest --preset release -R python_synthesize_test --output-on-failure
"""

import json
import os
import subprocess
import wave

import numpy as np
import pytest

import headmotion

SHARED = os.environ.get("HEADMOTION_SHARED_DIR", "")
CLI = os.environ.get("HEADMOTION_CLI", "")


def shared_path(relative):
    path = os.path.join(SHARED, relative)
    if not SHARED or not os.path.exists(path):
        pytest.skip(f"reference data absent: {path}")
    return path


@pytest.fixture(scope="session")
def speech():
    """A 10 s real recording (16 kHz mono, 16-bit) of the shared corpus."""
    return shared_path("corpus/styletalk/feifeili_clip1.wav")


@pytest.fixture(scope="session")
def speech_samples(speech):
    """Its samples as float32 at full scale 1, as libsndfile decodes 16-bit PCM."""
    return read_wav(speech)


@pytest.fixture(scope="session")
def db():
    return headmotion.Database.default()


def read_wav(path):
    """(samples, rate): 16-bit PCM as float32 (x / 32768), 1-D for mono, (frames, channels)."""
    with wave.open(path, "rb") as w:
        assert w.getsampwidth() == 2
        frames = np.frombuffer(w.readframes(w.getnframes()), dtype="<i2")
        channels, rate = w.getnchannels(), w.getframerate()
    samples = frames.astype(np.float32) / np.float32(32768)
    if channels > 1:
        samples = samples.reshape(-1, channels)
    return samples, rate


def write_wav(path, samples, rate):
    """Writes float samples in [-1, 1) as 16-bit PCM (exact for values k / 32768)."""
    data = np.asarray(samples)
    channels = 1 if data.ndim == 1 else data.shape[1]
    pcm = np.round(data * 32768).astype("<i2")
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(pcm.tobytes())


def run_cli(*args):
    """Runs the headmotion CLI; fails the test with its stderr unless it exits 0."""
    if not CLI:
        pytest.skip("HEADMOTION_CLI is not set")
    result = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    assert result.returncode == 0, f"headmotion {' '.join(map(str, args))}: {result.stderr}"
    return result.stdout


def one_take_manifest(path):
    """A manifest of one real take (15 s of speech with its 3DMM head motion)."""
    audio = shared_path("corpus/styletalk/feifeili_clip2_short.wav")
    motion = shared_path("corpus/styletalk/feifeili_clip2_short.mat")
    path.write_text(json.dumps({
        "format": "headmotion-corpus", "version": 1,
        "takes": [{"id": "feifeili", "speaker": "feifeili", "audio": audio, "motion": motion,
                   "motion_format": "3dmm-mat",
                   "options": {"fps": 30, "variable": "coeff", "angle_columns": [224, 227],
                               "translation_columns": [254, 257]}}]}))
    return path
