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

SOURCE = os.environ.get("HEADMOTION_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def first_python_block():
    with open(os.path.join(SOURCE, "docs", "embedding.md")) as f:
        text = f.read()
    match = re.search(r"```python\n(.*?)```", text, re.S)
    assert match, "docs/embedding.md has no python block"
    return match.group(1)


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
    code = first_python_block().replace('"speech.wav"', repr(speech))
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
