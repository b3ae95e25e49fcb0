"""Natural head motion for a talking character from its speech audio.

headmotion implements Chuang & Bregler, "Head Emotion" (Stanford CSTR 2003-02): speech is
analysed for pitch, cut into segments, matched against a database of captured speech with head
motion, and the best-joining sequence of recorded motion is chosen by dynamic programming. This
package is the C++ library with NumPy arrays in and out; it gives the `headmotion` command
line's results bit for bit, and releases the GIL while the library works, so that threads
synthesise in parallel.

    import headmotion
    motion = headmotion.synthesize("speech.wav", fps=60)
    motion.euler_deg          # (N, 3) yaw, pitch, roll in degrees
    motion.write("speech.bvh")

    samples, rate = ...       # float32 array, 1-D or (frames, channels)
    motion = headmotion.synthesize(samples, rate, seed=3)

Errors raise headmotion.Error subclasses (FormatError, NotFoundError, DataError, ...) whose
message is the library's 'FILE: LOCATION: REASON'. docs/embedding.md is the full guide.
"""

import operator as _operator
import os as _os

import numpy as _np

from ._headmotion import (
    NECK_OFFSET_M,
    TUNABLE_PARAMS,
    CorruptError,
    Database,
    DataError,
    Error,
    FormatError,
    HeadMotion,
    InternalError,
    InvalidArgumentError,
    IoError,
    NotFoundError,
    Pitch,
    Poses,
    Stream,
    UnsupportedError,
    __version__,
)
from . import _headmotion

__all__ = [
    "synthesize",
    "pitch",
    "import_motion",
    "Database",
    "HeadMotion",
    "Pitch",
    "Poses",
    "Stream",
    "Error",
    "InvalidArgumentError",
    "NotFoundError",
    "IoError",
    "FormatError",
    "UnsupportedError",
    "CorruptError",
    "DataError",
    "InternalError",
    "NECK_OFFSET_M",
    "TUNABLE_PARAMS",
    "__version__",
]


def _is_path(audio):
    return isinstance(audio, (str, bytes, _os.PathLike))


def _check_sample_rate(audio, sample_rate):
    """The rate an array of samples needs and a file must not be given."""
    if _is_path(audio):
        if sample_rate is not None:
            raise InvalidArgumentError(
                "sample_rate is for arrays of samples; an audio file states its own rate"
            )
        return None
    if not isinstance(audio, _np.ndarray):
        raise TypeError(
            "audio must be a path (str, bytes, os.PathLike) or a NumPy array of samples, not "
            + type(audio).__name__
        )
    if sample_rate is None:
        raise InvalidArgumentError(
            "audio is an array of samples: give its sample_rate in Hz, e.g. "
            "synthesize(samples, 16000)"
        )
    if isinstance(sample_rate, (bool, str, bytes)) or not hasattr(sample_rate, "__float__"):
        raise TypeError("sample_rate must be a number of Hz, not " + type(sample_rate).__name__)
    return float(sample_rate)


def _check_seed(seed):
    if isinstance(seed, bool):
        raise TypeError("seed must be an int, not bool")
    try:
        seed = _operator.index(seed)
    except TypeError:
        raise TypeError("seed must be an int, not " + type(seed).__name__) from None
    if not 0 <= seed < 2**64:
        raise InvalidArgumentError(
            "seed must be 0 (the best path) or a positive int below 2**64, not " + str(seed)
        )
    return seed


def synthesize(
    audio,
    sample_rate=None,
    *,
    fps=30.0,
    seed=0,
    intensity=1.0,
    still=False,
    translation=True,
    db=None,
    params=None,
):
    """Head motion for speech: what `headmotion synth AUDIO -o OUT` writes, as a HeadMotion.

    audio: a path to an audio file (anything libsndfile reads: WAV, FLAC, Ogg, MP3, ...), or a
        NumPy array of samples, float32 or float64 at full scale 1, 1-D (mono) or 2-D
        (frames, channels), C-contiguous. Channels are mixed to mono as a file's are, so a
        file's decoded samples give the file's motion. A file over ten minutes is synthesised
        in parts cut in pauses; an array is analysed whole.
    sample_rate: the array's rate in Hz (required for arrays, refused for files).
    fps: output frame rate, 1 to 1000. The motion covers the whole audio.
    seed: 0 gives the best path; any other value another plausible motion, always the same
        for the same seed.
    intensity: scales the motion around the neutral pose (0 to 10).
    still: a still head (identity rotation, zero offset).
    translation: synthesise head translation too (HeadMotion.translation_m), else None.
    db: a Database; None uses Database.default(), the built-in one.
    params: further tunable parameters by name, e.g. {"path.repeat_penalty": 2.0}
        (TUNABLE_PARAMS lists them; docs/synthesis.md explains them).

    Raises InvalidArgumentError for bad arguments (dtype, shape, range), DataError for NaN
    samples or too little audio, NotFoundError / FormatError / IoError for files.
    """
    seed = _check_seed(seed)
    rate = _check_sample_rate(audio, sample_rate)
    if rate is None:
        return _headmotion.synthesize_file(
            audio, db, fps, seed, intensity, still, translation, params
        )
    return _headmotion.synthesize_samples(
        audio, rate, db, fps, seed, intensity, still, translation, params
    )


def pitch(audio, sample_rate=None, **options):
    """The pitch (F0) contour of speech: what `headmotion pitch AUDIO` writes, as a Pitch.

    audio, sample_rate: as for synthesize().
    options (Praat's "To Pitch (ac)" defaults, 120 frames per second):
        floor_hz=75.0, ceiling_hz=600.0: the F0 range searched;
        time_step_s=1/120: frame interval;
        single_pass=False: True searches floor to ceiling in one pass as Praat does, instead of
            first finding the speaker's own range within it;
        silence_threshold=0.03, voicing_threshold=0.45, octave_cost=0.01,
        octave_jump_cost=0.35, voiced_unvoiced_cost=0.14, max_candidates=15.

    Returns a Pitch with arrays time_s, f0_hz (0 when unvoiced), strength, intensity_db.
    """
    unknown = sorted(set(options) - set(_headmotion.PITCH_DEFAULTS))
    if unknown:
        raise TypeError(
            "pitch() got unknown options "
            + ", ".join(unknown)
            + " (known: "
            + ", ".join(_headmotion.PITCH_DEFAULTS)
            + ")"
        )
    settings = dict(_headmotion.PITCH_DEFAULTS)
    settings.update(options)
    rate = _check_sample_rate(audio, sample_rate)
    if rate is None:
        return _headmotion.pitch_file(audio, **settings)
    return _headmotion.pitch_samples(audio, rate, **settings)


def import_motion(
    path,
    *,
    format="auto",
    reference=None,
    head=None,
    markers=None,
    frame_time_s=None,
    fps=None,
    take=None,
):
    """Head motion from a capture file: what `headmotion import PATH` reads, as a HeadMotion.

    path: BVH, C3D, SMPL-X .npz, 3DMM .mat, ARKit or OpenFace CSV, or a file headmotion
        wrote (head-track CSV, motion JSON, glTF / GLB, BVH).
    format: "auto" (detected from the content), "bvh", "c3d", "smplx-npz", "3dmm-mat",
        "arkit-csv", "openface-csv", "head-track-csv", "motion-json" or "gltf".
    reference: the joint the head orientation is relative to, or "world"; None: the nearest
        spine or chest joint above the head.
    head: the head joint or glTF node; None: "Head" or the closest match.
    markers: C3D head markers, e.g. ["LFHD", "RFHD", "LBHD", "RBHD"]; None: detected.
    frame_time_s: replaces the file's frame time (BVH "Frame Time").
    fps: the rate of files that state none (3DMM .mat), or to override it.
    take: path is then a corpus manifest, and this take is imported with its options.

    The motion is in the canonical head frame; .valid marks frames without a sample.
    """
    return _headmotion.import_motion(
        path,
        format,
        reference,
        head,
        list(markers) if markers is not None else [],
        frame_time_s,
        fps,
        take,
    )
