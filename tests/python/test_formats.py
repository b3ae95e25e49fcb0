"""HeadMotion.write and headmotion.import_motion: round trips through every export format, the
CLI's import for the same files, motion from arrays, and the arrays' ownership."""

import gc

import numpy as np
import pytest

import headmotion
from conftest import run_cli, shared_path

# Format, the largest quaternion difference after a write and a read (docs/formats/export.md).
FORMATS = [("csv", 0.0), ("json", 0.0), ("bvh", 2e-6), ("gltf", 2e-6), ("glb", 2e-6)]


@pytest.fixture(scope="module")
def motion(speech):
    return headmotion.synthesize(speech, fps=25)


def same_rotations(a, b):
    """The largest difference of unit quaternions, q and -q being one rotation."""
    sign = np.sign(np.sum(a * b, axis=1))[:, None]
    return np.max(np.abs(a - sign * b))


@pytest.mark.parametrize("fmt, tolerance", FORMATS)
def test_every_format_round_trips(motion, tmp_path, fmt, tolerance):
    path = tmp_path / f"motion.{fmt}"
    motion.write(path)
    assert path.read_bytes() == motion.to_bytes(fmt)
    back = headmotion.import_motion(path)
    assert len(back) == len(motion) and back.fps == pytest.approx(motion.fps)
    assert same_rotations(back.quaternions, motion.quaternions) <= tolerance
    assert np.allclose(back.translation_m, motion.translation_m, rtol=0, atol=max(tolerance, 1e-7))
    if tolerance == 0.0:
        for name in ("quaternions", "euler_deg", "translation_m"):
            assert np.array_equal(getattr(back, name), getattr(motion, name)), name
    # CSV states times, from which the reader derives the rate; JSON states the rate.
    assert np.allclose(back.times, motion.times, rtol=0, atol=1e-9)
    if fmt == "json":
        assert np.array_equal(back.times, motion.times)


@pytest.mark.parametrize("fmt", ["csv", "bvh", "json", "gltf"])
def test_the_cli_imports_what_the_module_writes_as_the_module_does(motion, tmp_path, fmt):
    path = tmp_path / f"motion.{fmt}"
    motion.write(path)
    run_cli("import", path, "-o", tmp_path / "cli.csv")
    assert headmotion.import_motion(path).to_bytes("csv") == (tmp_path / "cli.csv").read_bytes()


def test_the_format_can_be_named(motion, tmp_path):
    motion.write(tmp_path / "motion.dat", format="bvh")
    assert (tmp_path / "motion.dat").read_bytes() == motion.to_bytes("bvh")
    motion.write(tmp_path / "upper.CSV")
    assert (tmp_path / "upper.CSV").read_bytes() == motion.to_bytes("csv")
    with pytest.raises(headmotion.InvalidArgumentError, match=r"\.bvh"):
        motion.write(tmp_path / "motion.txt")
    with pytest.raises(headmotion.InvalidArgumentError, match="fbx"):
        motion.write(tmp_path / "motion.bvh", format="fbx")
    with pytest.raises(headmotion.InvalidArgumentError, match="rotation"):
        motion.write(tmp_path / "motion.bvh", rotation_order="QXZ")
    with pytest.raises(headmotion.InvalidArgumentError):
        motion.write(tmp_path / "motion.bvh", joint="")
    with pytest.raises(headmotion.IoError) as error:
        motion.write(tmp_path / "no" / "such" / "motion.csv")
    assert error.value.file.endswith("motion.csv")
    assert not (tmp_path / "motion.txt").exists() and not (tmp_path / "no").exists()


def test_export_options_reach_the_files(motion):
    bvh = motion.to_bytes("bvh", joint="Head", parent="Neck", rotation_order="ZXY",
                          translation=False, bvh_decimals=3).decode()
    assert "ROOT Neck" in bvh and "JOINT Head" in bvh
    assert "Zrotation Xrotation Yrotation" in bvh and "Xposition" not in bvh.split("JOINT")[1]
    assert len(motion.to_bytes("gltf", gltf_mesh=False)) < len(motion.to_bytes("gltf"))
    assert b'"name": "talk"' in motion.to_bytes("json", animation_name="talk")


def test_motion_from_arrays(tmp_path, motion):
    again = headmotion.HeadMotion.from_arrays(
        motion.quaternions, motion.fps, translation_m=motion.translation_m)
    assert again.to_bytes("csv") == motion.to_bytes("csv")
    assert again.explanation is None
    yaw = np.radians(np.linspace(0, 30, 5))
    q = np.stack([np.cos(yaw / 2), 0 * yaw, np.sin(yaw / 2), 0 * yaw], axis=1)
    valid = np.array([True, True, False, True, True])
    gappy = headmotion.HeadMotion.from_arrays(q, 10.0, valid=valid, start_time_s=2.0)
    assert np.allclose(gappy.euler_deg[:, 0], np.linspace(0, 30, 5))
    assert np.array_equal(gappy.times, 2.0 + np.arange(5) / 10.0)
    assert gappy.valid.dtype == np.bool_ and np.array_equal(gappy.valid, valid)
    assert gappy.translation_m is None
    gappy.write(tmp_path / "gappy.json")  # JSON and CSV keep gaps ...
    assert np.array_equal(headmotion.import_motion(tmp_path / "gappy.json").valid, valid)
    with pytest.raises(headmotion.Error, match="gap"):  # ... BVH and glTF cannot.
        gappy.write(tmp_path / "gappy.bvh")
    with pytest.raises(headmotion.Error, match="unit"):
        headmotion.HeadMotion.from_arrays(q * 2, 10.0)
    with pytest.raises(headmotion.InvalidArgumentError, match=r"\(frames, 4\)"):
        headmotion.HeadMotion.from_arrays(q[:, :3], 10.0)
    with pytest.raises(headmotion.InvalidArgumentError, match="frames"):
        headmotion.HeadMotion.from_arrays(q, 10.0, translation_m=np.zeros((4, 3)))
    with pytest.raises(headmotion.InvalidArgumentError, match="fps"):
        headmotion.HeadMotion.from_arrays(q, 0.0)
    with pytest.raises(TypeError):
        headmotion.HeadMotion.from_arrays(q.tolist(), 10.0)


def test_importing_a_capture_gives_the_cli_track(tmp_path):
    bvh = shared_path("corpus/beat/2_scott_0_1_1.bvh")
    run_cli("import", bvh, "--reference", "Spine3", "--head", "Head", "--frame-time",
            "0.0666666666666667", "-o", tmp_path / "cli.csv")
    track = headmotion.import_motion(bvh, reference="Spine3", head="Head",
                                     frame_time_s=0.0666666666666667)
    assert track.to_bytes("csv") == (tmp_path / "cli.csv").read_bytes()
    assert track.fps == pytest.approx(15.0) and track.explanation is None

    manifest = shared_path("corpus/manifest.json")
    run_cli("import", manifest, "--take", "styletalk-feifeili-clip1", "-o", tmp_path / "take.csv")
    take = headmotion.import_motion(manifest, take="styletalk-feifeili-clip1")
    assert take.to_bytes("csv") == (tmp_path / "take.csv").read_bytes()


def test_import_errors_name_the_file(tmp_path, speech):
    manifest = shared_path("corpus/manifest.json")
    with pytest.raises(headmotion.InvalidArgumentError, match="takes: "):
        headmotion.import_motion(manifest)
    with pytest.raises(headmotion.NotFoundError, match="nobody"):
        headmotion.import_motion(manifest, take="nobody")
    with pytest.raises(headmotion.NotFoundError) as error:
        headmotion.import_motion(tmp_path / "none.bvh")
    assert error.value.file == str(tmp_path / "none.bvh")
    assert str(error.value).startswith(str(tmp_path / "none.bvh") + ": ")
    with pytest.raises(headmotion.InvalidArgumentError, match="mp4"):
        headmotion.import_motion(speech, format="mp4")
    with pytest.raises(headmotion.Error) as error:
        headmotion.import_motion(speech)  # Audio is no motion.
    assert error.value.file == speech
    bvh = shared_path("corpus/beat/2_scott_0_1_1.bvh")
    with pytest.raises(headmotion.NotFoundError, match="Nope"):
        headmotion.import_motion(bvh, head="Nope")
    with pytest.raises(headmotion.InvalidArgumentError, match="fps"):
        headmotion.import_motion(bvh, fps=-1.0)


def test_arrays_are_read_only_views_that_keep_their_motion(speech):
    quaternions = headmotion.synthesize(speech, fps=5).quaternions
    gc.collect()
    assert quaternions.shape == (50, 4) and not quaternions.flags.writeable
    assert np.allclose(np.linalg.norm(quaternions, axis=1), 1.0)
    with pytest.raises(ValueError):
        quaternions[0, 0] = 2.0
