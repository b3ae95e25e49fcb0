"""Bad input to the Python module, one case each: a clear exception of the right class with a
message saying what is wrong, never a crash."""

import pathlib

import numpy as np
import pytest

import headmotion

RATE = 16000


def tone(seconds=1.0, rate=RATE):
    t = np.arange(int(seconds * rate)) / rate
    return (0.3 * np.sin(2 * np.pi * 180 * t)).astype(np.float32)


@pytest.mark.parametrize("dtype", ["int16", "int32", "uint8", "float16", "complex64", "bool",
                                   "object"])
def test_sample_types_other_than_float32_and_float64(dtype):
    samples = np.zeros(RATE, dtype=dtype)
    with pytest.raises(headmotion.InvalidArgumentError, match="float32 or float64"):
        headmotion.synthesize(samples, RATE)
    with pytest.raises(headmotion.InvalidArgumentError, match="float32 or float64"):
        headmotion.pitch(samples, RATE)


def test_integer_pcm_is_told_how_to_convert():
    with pytest.raises(headmotion.InvalidArgumentError, match="32768"):
        headmotion.synthesize(np.zeros(RATE, np.int16), RATE)


@pytest.mark.parametrize("shape", [(), (2, 3, RATE)])
def test_shapes_other_than_1d_and_2d(shape):
    samples = np.zeros(shape, np.float32)
    with pytest.raises(headmotion.InvalidArgumentError, match="1-D .* or 2-D"):
        headmotion.synthesize(samples, RATE)


def test_channels_first_arrays_are_refused_with_a_hint():
    with pytest.raises(headmotion.InvalidArgumentError, match="transpose"):
        headmotion.synthesize(np.zeros((2, RATE), np.float32), RATE)
    with pytest.raises(headmotion.InvalidArgumentError, match="channels"):
        headmotion.synthesize(np.zeros((RATE, 0), np.float32), RATE)


@pytest.mark.parametrize("make", [
    lambda x: x[::2],
    lambda x: np.asfortranarray(np.stack([x, x], axis=1)),
    lambda x: np.stack([x, x]).T,
], ids=["strided", "fortran", "transposed"])
def test_non_contiguous_arrays(make):
    with pytest.raises(headmotion.InvalidArgumentError, match="C-contiguous"):
        headmotion.synthesize(make(tone()), RATE)


def test_non_native_byte_order():
    with pytest.raises(headmotion.InvalidArgumentError, match="byte order"):
        headmotion.synthesize(tone().astype(">f4"), RATE)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_samples_that_are_not_finite(bad):
    samples = tone()
    samples[1234] = bad
    with pytest.raises(headmotion.DataError, match="sample 1234 .* not a finite number"):
        headmotion.synthesize(samples, RATE)
    with pytest.raises(headmotion.DataError, match="sample 1234"):
        headmotion.pitch(samples, RATE)


def test_too_little_audio():
    with pytest.raises(headmotion.DataError, match="no audio samples"):
        headmotion.synthesize(np.zeros(0, np.float32), RATE)
    with pytest.raises(headmotion.DataError, match="at least"):
        headmotion.synthesize(tone(0.01), RATE)


def test_silence_gives_idle_motion_with_a_warning():
    motion = headmotion.synthesize(np.zeros(2 * RATE, np.float32), RATE)
    assert len(motion) == 60 and motion.warnings


@pytest.mark.parametrize("rate, error", [
    (None, headmotion.InvalidArgumentError), (0, headmotion.InvalidArgumentError),
    (-8000, headmotion.InvalidArgumentError), (float("nan"), headmotion.InvalidArgumentError),
    (5e6, headmotion.InvalidArgumentError), ("16000", TypeError), (True, TypeError),
])
def test_sample_rates(rate, error):
    with pytest.raises(error):
        headmotion.synthesize(tone(), rate)


def test_a_file_has_its_own_rate(speech):
    with pytest.raises(headmotion.InvalidArgumentError, match="states its own rate"):
        headmotion.synthesize(speech, 16000)


@pytest.mark.parametrize("audio", [[0.0] * RATE, 3, None, {"samples": 1}])
def test_audio_that_is_neither_a_path_nor_an_array(audio):
    with pytest.raises(TypeError, match="path .* or a NumPy array"):
        headmotion.synthesize(audio, RATE)


@pytest.mark.parametrize("options, error, words", [
    ({"seed": -1}, headmotion.InvalidArgumentError, "seed"),
    ({"seed": 2**64}, headmotion.InvalidArgumentError, "seed"),
    ({"seed": 1.5}, TypeError, "seed"),
    ({"seed": True}, TypeError, "seed"),
    ({"fps": 0}, headmotion.InvalidArgumentError, "output.fps"),
    ({"fps": 2000}, headmotion.InvalidArgumentError, "output.fps"),
    ({"fps": float("nan")}, headmotion.InvalidArgumentError, "fps"),
    ({"intensity": -1}, headmotion.InvalidArgumentError, "output.intensity"),
    ({"params": [("path.alpha", 1)]}, TypeError, "dict"),
    ({"params": {"path.alpha": "1"}}, TypeError, "number"),
    ({"params": {"path.alpha": float("inf")}}, headmotion.InvalidArgumentError, "path.alpha"),
    ({"db": "default.hmdb"}, TypeError, ""),
])
def test_bad_synthesis_options(options, error, words):
    with pytest.raises(error, match=words):
        headmotion.synthesize(tone(), RATE, **options)


def test_bad_files(tmp_path):
    missing = tmp_path / "missing.wav"
    with pytest.raises(headmotion.NotFoundError) as error:
        headmotion.synthesize(missing)
    assert error.value.file == str(missing) and str(error.value).startswith(str(missing))
    with pytest.raises(headmotion.Error):
        headmotion.synthesize(tmp_path)  # A folder.
    text = tmp_path / "notes.wav"
    text.write_text("not audio at all\n" * 100)
    with pytest.raises(headmotion.FormatError) as error:
        headmotion.synthesize(text)
    assert error.value.file == str(text) and error.value.code == "format"
    with pytest.raises(headmotion.InvalidArgumentError, match="NUL"):
        headmotion.synthesize("a\0b.wav")


def test_paths_as_str_bytes_and_pathlib(speech):
    a = headmotion.synthesize(speech, fps=5)
    b = headmotion.synthesize(pathlib.Path(speech), fps=5)
    c = headmotion.synthesize(speech.encode(), fps=5)
    assert np.array_equal(a.quaternions, b.quaternions)
    assert np.array_equal(a.quaternions, c.quaternions)


def test_error_classes():
    assert issubclass(headmotion.InvalidArgumentError, headmotion.Error)
    assert issubclass(headmotion.InvalidArgumentError, ValueError)
    assert issubclass(headmotion.DataError, ValueError)
    assert issubclass(headmotion.FormatError, ValueError)
    assert issubclass(headmotion.NotFoundError, LookupError)
    assert issubclass(headmotion.IoError, OSError)
    for cls in (headmotion.UnsupportedError, headmotion.CorruptError, headmotion.InternalError):
        assert issubclass(cls, headmotion.Error)
    assert headmotion.Error.__module__ == "headmotion"
    try:
        headmotion.synthesize(np.zeros(0, np.float32), RATE)
    except headmotion.Error as e:
        assert e.code == "data" and e.reason == "contains no audio samples"
        assert e.file == "" and e.location == "" and str(e) == e.reason
