"""Type stubs of the headmotion package (the compiled classes and the package's functions)."""

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
NECK_OFFSET_M: float
"""Rest offset of the head joint above the neck (m, +Y) that synthesised translations carry."""
TUNABLE_PARAMS: list[str]
"""Names accepted in synthesize(params=...), e.g. 'path.repeat_penalty'."""

PathLike = Union[str, bytes, os.PathLike[str], os.PathLike[bytes]]
Samples = Union[npt.NDArray[np.float32], npt.NDArray[np.float64]]
Audio = Union[PathLike, Samples]

class Error(Exception):
    """Any failure the headmotion library reports; str() is 'FILE: LOCATION: REASON'."""

    code: str
    file: str
    location: str
    reason: str

class InvalidArgumentError(Error, ValueError):
    """A parameter outside its range, or an argument of the wrong kind (dtype, shape, NaN)."""

class NotFoundError(Error, LookupError):
    """A file, take, joint, marker or column that does not exist."""

class IoError(Error, OSError):
    """The operating system refused a read or a write."""

class FormatError(Error, ValueError):
    """The content does not follow its format."""

class UnsupportedError(Error):
    """Valid content this version cannot handle."""

class CorruptError(Error):
    """A checksum or an internal consistency check failed."""

class DataError(Error, ValueError):
    """Well-formed input whose values are unusable (NaN samples, silence, too short)."""

class InternalError(Error):
    """A library headmotion calls failed in an unexpected way."""

class Database:
    """A motion database: captured speech with head motion, immutable and thread-safe."""

    @staticmethod
    def load(path: PathLike) -> Database:
        """Opens and validates a database file (.hmdb)."""
    @staticmethod
    def default() -> Database:
        """The built-in database, opened once per process."""
    @staticmethod
    def build(
        manifest: PathLike,
        output: Optional[PathLike] = None,
        *,
        exclude: Sequence[str] = (),
        mirror: bool = True,
        jobs: int = 0,
    ) -> Database:
        """Builds a database from a corpus manifest, as `headmotion db build` does."""
    def info(self) -> dict[str, Any]:
        """The summary `headmotion db info --json` prints."""
    @property
    def path(self) -> str:
        """The file it was opened from ('' when built in memory)."""
    @property
    def take_count(self) -> int: ...
    @property
    def phrase_count(self) -> int: ...
    @property
    def segment_count(self) -> int: ...
    @property
    def frame_rate_hz(self) -> float: ...
    @property
    def take_ids(self) -> list[str]: ...
    @property
    def notes(self) -> list[str]:
        """What building it noted; empty when opened."""

class HeadMotion:
    """Head motion at a constant frame rate, immutable; arrays are read-only views."""

    @property
    def times(self) -> npt.NDArray[np.float64]:
        """(N,) frame times in seconds: start_time_s + i / fps."""
    @property
    def quaternions(self) -> npt.NDArray[np.float64]:
        """(N, 4) head rotations, w x y z, canonical head frame."""
    @property
    def euler_deg(self) -> npt.NDArray[np.float64]:
        """(N, 3) yaw, pitch, roll in degrees."""
    @property
    def translation_m(self) -> Optional[npt.NDArray[np.float64]]:
        """(N, 3) head position relative to the neck joint (m), or None."""
    @property
    def valid(self) -> Optional[npt.NDArray[np.bool_]]:
        """(N,) False where a capture has no sample; None when every frame has one."""
    @property
    def fps(self) -> float: ...
    @property
    def start_time_s(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def explanation(self) -> Optional[dict[str, Any]]:
        """For synthesised motion, the `synth --explain` document; else None."""
    def __len__(self) -> int: ...
    def write(
        self,
        path: PathLike,
        format: Optional[str] = None,
        *,
        translation: bool = True,
        joint: str = "head",
        parent: str = "neck",
        rotation_order: str = "YXZ",
        animation_name: str = "head_motion",
        head_length_m: float = 0.25,
        bvh_metres_per_unit: float = 0.01,
        bvh_decimals: int = 6,
        gltf_mesh: bool = True,
    ) -> None:
        """Writes csv, bvh, json, gltf or glb (format None: by the extension), atomically."""
    def to_bytes(
        self,
        format: str,
        *,
        translation: bool = True,
        joint: str = "head",
        parent: str = "neck",
        rotation_order: str = "YXZ",
        animation_name: str = "head_motion",
        head_length_m: float = 0.25,
        bvh_metres_per_unit: float = 0.01,
        bvh_decimals: int = 6,
        gltf_mesh: bool = True,
    ) -> bytes:
        """The bytes write() would write in `format`."""
    @staticmethod
    def from_arrays(
        quaternions: npt.ArrayLike,
        fps: float,
        *,
        translation_m: Optional[npt.ArrayLike] = None,
        valid: Optional[npt.ArrayLike] = None,
        start_time_s: float = 0.0,
    ) -> HeadMotion:
        """Head motion from (N, 4) w x y z quaternions and optional (N, 3) translations."""

class Pitch:
    """A pitch (F0) track, immutable; arrays are read-only, one value per frame."""

    @property
    def time_s(self) -> npt.NDArray[np.float64]: ...
    @property
    def f0_hz(self) -> npt.NDArray[np.float64]:
        """F0 per frame, 0 when unvoiced."""
    @property
    def strength(self) -> npt.NDArray[np.float64]: ...
    @property
    def intensity_db(self) -> npt.NDArray[np.float64]: ...
    @property
    def search_floor_hz(self) -> float: ...
    @property
    def search_ceiling_hz(self) -> float: ...
    @property
    def sample_rate(self) -> float: ...
    @property
    def duration_s(self) -> float: ...
    def __len__(self) -> int: ...
    def write(self, path: PathLike, format: Optional[str] = None) -> None:
        """Writes csv, json or pitchtier (format None: by the extension)."""

class Poses:
    """Poses pulled from a Stream, in frame order; arrays are read-only."""

    @property
    def frames(self) -> npt.NDArray[np.int64]: ...
    @property
    def times(self) -> npt.NDArray[np.float64]: ...
    @property
    def quaternions(self) -> npt.NDArray[np.float64]: ...
    @property
    def euler_deg(self) -> npt.NDArray[np.float64]: ...
    @property
    def translation_m(self) -> Optional[npt.NDArray[np.float64]]: ...
    def __len__(self) -> int: ...

class Stream:
    """Head motion for speech still arriving, with a fixed latency."""

    def __init__(
        self,
        sample_rate: float,
        *,
        lookahead_s: float = 0.12,
        fps: float = 30.0,
        seed: int = 0,
        intensity: float = 1.0,
        still: bool = False,
        translation: bool = True,
        db: Optional[Database] = None,
        params: Optional[dict[str, float]] = None,
        keep: bool = False,
    ) -> None: ...
    def push(self, samples: Samples) -> None:
        """Adds float32/float64 samples, 1-D or (frames, channels)."""
    def pull(self) -> Poses:
        """The poses that became final since the last pull."""
    def cue(
        self,
        kind: str,
        time_s: float,
        *,
        strength: Optional[float] = None,
        duration_s: Optional[float] = None,
        yaw_deg: Optional[float] = None,
        pitch_deg: Optional[float] = None,
    ) -> None:
        """A cue (nod, shake, tilt, still, look_at) for the poses not final yet."""
    def cue_osc(self, packet: bytes) -> int:
        """The cues of one OSC packet; returns how many were pushed."""
    def finish(self) -> None:
        """Ends the audio: every remaining pose becomes final."""
    def motion(self) -> HeadMotion:
        """Every pose pulled so far as one HeadMotion (needs keep=True)."""
    @property
    def sample_rate(self) -> float: ...
    @property
    def fps(self) -> float: ...
    @property
    def lookahead_s(self) -> float: ...
    @property
    def latency_s(self) -> float: ...
    @property
    def finished(self) -> bool: ...

def synthesize(
    audio: Audio,
    sample_rate: Optional[float] = None,
    *,
    fps: float = 30.0,
    seed: int = 0,
    intensity: float = 1.0,
    still: bool = False,
    translation: bool = True,
    db: Optional[Database] = None,
    params: Optional[dict[str, float]] = None,
) -> HeadMotion:
    """Head motion for speech: what `headmotion synth AUDIO -o OUT` writes."""

def pitch(
    audio: Audio,
    sample_rate: Optional[float] = None,
    *,
    floor_hz: float = 75.0,
    ceiling_hz: float = 600.0,
    time_step_s: float = 1.0 / 120.0,
    single_pass: bool = False,
    silence_threshold: float = 0.03,
    voicing_threshold: float = 0.45,
    octave_cost: float = 0.01,
    octave_jump_cost: float = 0.35,
    voiced_unvoiced_cost: float = 0.14,
    max_candidates: int = 15,
) -> Pitch:
    """The pitch (F0) contour of speech: what `headmotion pitch AUDIO` writes."""

def import_motion(
    path: PathLike,
    *,
    format: str = "auto",
    reference: Optional[str] = None,
    head: Optional[str] = None,
    markers: Optional[Sequence[str]] = None,
    frame_time_s: Optional[float] = None,
    fps: Optional[float] = None,
    take: Optional[str] = None,
) -> HeadMotion:
    """Head motion from a capture file: what `headmotion import PATH` reads."""
