"""headmotion.Stream, the streaming synthesiser, against `headmotion live` on a real recording."""

import struct
import threading

import numpy as np
import pytest

import headmotion
from conftest import run_cli


def stream_in_chunks(samples, rate, sizes, **options):
    """Pushes `samples` in chunks cycling through `sizes`, pulling after each; all poses."""
    stream = headmotion.Stream(rate, **options)
    pulled, offset, k = [], 0, 0
    while offset < len(samples):
        chunk = samples[offset:offset + sizes[k % len(sizes)]]
        stream.push(chunk)
        pulled.append(stream.pull())
        offset, k = offset + len(chunk), k + 1
    during = sum(len(p) for p in pulled)
    stream.finish()
    pulled.append(stream.pull())
    return stream, pulled, during


def concatenate(pulled, name):
    return np.concatenate([getattr(p, name) for p in pulled if len(p)])


def test_the_stream_gives_the_cli_live_track(speech, speech_samples, tmp_path):
    samples, rate = speech_samples
    run_cli("live", speech, "-o", tmp_path / "cli.json", "-q")
    stream, pulled, during = stream_in_chunks(samples, rate, [160, 1, 4000, 333], keep=True)
    frames = concatenate(pulled, "frames")
    assert np.array_equal(frames, np.arange(300))  # round(10.0078 s * 30 fps), each once
    assert during > 250  # Most poses were final while the audio was still arriving.
    motion = stream.motion()
    assert motion.to_bytes("json") == (tmp_path / "cli.json").read_bytes()
    assert np.array_equal(concatenate(pulled, "quaternions"), motion.quaternions)
    assert np.array_equal(concatenate(pulled, "translation_m"), motion.translation_m)
    assert np.array_equal(concatenate(pulled, "euler_deg"), motion.euler_deg)
    assert np.array_equal(concatenate(pulled, "times"), frames / 30.0)
    assert stream.finished and stream.fps == 30.0 and stream.sample_rate == rate
    assert 0.05 < stream.lookahead_s <= stream.latency_s < 1.0


def test_chunking_and_channels_do_not_change_the_poses(speech_samples):
    samples, rate = speech_samples
    _, whole, _ = stream_in_chunks(samples, rate, [len(samples)], seed=4, fps=50)
    stereo = np.ascontiguousarray(np.stack([samples, samples], axis=1))
    _, chunked, _ = stream_in_chunks(stereo.astype(np.float64), rate, [777, 12345], seed=4,
                                     fps=50)
    assert np.array_equal(concatenate(whole, "quaternions"), concatenate(chunked, "quaternions"))
    assert len(concatenate(whole, "frames")) == 500


def test_bad_input_is_refused_and_the_stream_goes_on(speech_samples):
    samples, rate = speech_samples
    reference, _, _ = stream_in_chunks(samples, rate, [8000], keep=True)
    stream = headmotion.Stream(rate, keep=True)
    for i, start in enumerate(range(0, len(samples), 8000)):
        if i == 3:
            bad = samples[start:start + 10].copy()
            bad[7] = np.nan
            with pytest.raises(headmotion.DataError, match=f"sample {start + 7} "):
                stream.push(bad)
            with pytest.raises(headmotion.InvalidArgumentError, match="float32 or float64"):
                stream.push(np.zeros(10, np.int16))
            with pytest.raises(headmotion.InvalidArgumentError, match="C-contiguous"):
                stream.push(samples[start:start + 20:2])
        stream.push(samples[start:start + 8000])
        stream.pull()
    stream.finish()
    stream.finish()  # A second finish does nothing.
    stream.pull()
    assert np.array_equal(stream.motion().quaternions, reference.motion().quaternions)
    with pytest.raises(headmotion.InvalidArgumentError, match="finished"):
        stream.push(samples[:100])


def test_bad_parameters(speech_samples):
    samples, rate = speech_samples
    with pytest.raises(headmotion.InvalidArgumentError, match="lookahead"):
        headmotion.Stream(rate, lookahead_s=3.0)
    with pytest.raises(headmotion.InvalidArgumentError, match="sample rate"):
        headmotion.Stream(0)
    with pytest.raises(headmotion.DataError, match="too low for a pitch ceiling"):
        headmotion.Stream(800)
    with pytest.raises(headmotion.InvalidArgumentError, match="output.fps"):
        headmotion.Stream(rate, fps=5000)
    with pytest.raises(TypeError):
        headmotion.Stream(rate, 0.1)  # Everything but the rate is by keyword.
    stream = headmotion.Stream(rate, translation=False)
    with pytest.raises(headmotion.InvalidArgumentError, match="keep"):
        stream.motion()
    with pytest.raises(headmotion.DataError, match="no audio"):
        stream.finish()
    stream.push(samples[:32000])
    poses = stream.pull()
    assert len(poses) > 0 and poses.translation_m is None
    assert poses.quaternions.shape == (len(poses), 4) and poses.frames.dtype == np.int64


def test_threads_sharing_a_stream_are_serialised(speech_samples):
    samples, rate = speech_samples
    stream = headmotion.Stream(rate)
    chunk = samples[:1600]
    poses = []

    def feed():
        for _ in range(20):
            stream.push(chunk)
            poses.append(len(stream.pull()))

    threads = [threading.Thread(target=feed) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    stream.finish()
    poses.append(len(stream.pull()))
    assert sum(poses) == round(60 * 1600 / rate * 30)


def osc_message(address, *floats):
    """One OSC 1.0 message of float32 arguments."""
    def pad(b):
        return b + b"\0" * (4 - len(b) % 4)
    return (pad(address.encode()) + pad(b"," + b"f" * len(floats)) +
            b"".join(struct.pack(">f", f) for f in floats))


def test_cues_as_keywords_and_as_osc_packets(speech_samples):
    samples, rate = speech_samples

    def mean_yaw(**cues):
        stream = headmotion.Stream(rate, keep=True)
        if "cue" in cues:
            stream.cue(**cues["cue"])
        if "osc" in cues:
            assert stream.cue_osc(cues["osc"]) == 1
        stream.push(samples)
        stream.finish()
        stream.pull()
        euler = stream.motion().euler_deg
        return euler[120:240, 0].mean()  # 4 to 8 s at 30 fps.

    plain = mean_yaw()
    turned = mean_yaw(cue={"kind": "look_at", "time_s": 3.0, "yaw_deg": -25, "pitch_deg": 0})
    by_osc = mean_yaw(osc=osc_message("/headmotion/cue/look_at/at", 3.0, -25.0, 0.0))
    assert turned - plain == pytest.approx(-25.0, abs=3.0)
    assert by_osc == turned

    stream = headmotion.Stream(rate)
    stream.cue("nod", 1.0, strength=1.5)
    with pytest.raises(headmotion.DataError, match="overlaps"):
        stream.cue("shake", 1.1)
    with pytest.raises(headmotion.DataError, match="unknown kind 'blink'"):
        stream.cue("blink", 2.0)
    with pytest.raises(headmotion.DataError, match="strength 7 outside"):
        stream.cue_osc(osc_message("/headmotion/cue/tilt/at", 4.0, 7.0))
    with pytest.raises(headmotion.DataError, match="not an OSC packet"):
        stream.cue_osc(b"junk")
    assert stream.cue_osc(osc_message("/headmotion/cue/tilt/at", 4.0, 1.0)) == 1
    stream.push(samples[:16000])
    assert len(stream.pull()) > 0
