"""The Python example of docs/embedding.md runs as written, on a real recording. Without
python3-matplotlib a stand-in records the plot calls (the docs example plots; the tests do not
depend on matplotlib)."""

import os
import re
import sys
import types

import numpy as np
import pytest

import headmotion
from conftest import one_take_manifest, shared_path

SOURCE = os.environ.get("HEADMOTION_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def python_blocks():
    with open(os.path.join(SOURCE, "docs", "embedding.md")) as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), re.S)
    assert len(blocks) == 2, "docs/embedding.md should hold two python blocks"
    return blocks


class Recorder:
    """Stands in for a matplotlib figure and axes: records plot calls, writes the figure file."""

    def __init__(self):
        self.lines = []

    def plot(self, x, y, label=None):
        self.lines.append((np.asarray(x), np.asarray(y), label))

    def savefig(self, path, **_):
        with open(path, "wb") as f:
            f.write(b"figure")

    def __getattr__(self, name):  # set_xlabel, legend, ...
        return lambda *args, **kwargs: None


@pytest.fixture
def pyplot(monkeypatch):
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        return plt, None
    except ImportError:
        recorder = Recorder()
        plt = types.ModuleType("matplotlib.pyplot")
        plt.subplots = lambda **_: (recorder, recorder)
        package = types.ModuleType("matplotlib")
        package.pyplot = plt
        monkeypatch.setitem(sys.modules, "matplotlib", package)
        monkeypatch.setitem(sys.modules, "matplotlib.pyplot", plt)
        return plt, recorder


def test_the_python_example_runs(speech, tmp_path, monkeypatch, pyplot):
    _, recorder = pyplot
    code = python_blocks()[0].replace('"speech.wav"', repr(speech))
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(code, "docs/embedding.md", "exec"), namespace)
    motion = namespace["motion"]
    assert isinstance(motion, headmotion.HeadMotion) and len(motion) == 300
    assert (tmp_path / "speech-motion.png").stat().st_size > 0
    assert len(headmotion.import_motion(tmp_path / "speech.bvh")) == 300
    if recorder is not None:
        assert [label for _, _, label in recorder.lines] == ["yaw", "pitch", "roll"]
        for x, y, _ in recorder.lines:
            assert x.shape == y.shape == (300,)


def test_the_second_python_example_runs(speech, tmp_path, monkeypatch):
    manifest = one_take_manifest(tmp_path / "manifest.json")
    take = shared_path("corpus/zeggs/067_Speech_2_x_1_0.bvh")
    code = (python_blocks()[1].replace('"speech.wav"', repr(speech))
            .replace('"my_corpus/manifest.json"', repr(str(manifest)))
            .replace('"take.bvh"', repr(take)))
    monkeypatch.chdir(tmp_path)
    namespace = {"headmotion": headmotion}
    exec(compile(code, "docs/embedding.md", "exec"), namespace)
    assert namespace["motion"].translation_m is None
    for name in ("my.hmdb", "speech-3.glb", "speech.PitchTier", "live.json"):
        assert (tmp_path / name).stat().st_size > 0, name
    assert len(headmotion.import_motion(tmp_path / "live.json")) == 300
