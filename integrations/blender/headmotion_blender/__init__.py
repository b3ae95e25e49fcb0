# Head motion from speech: a Blender add-on that runs `headmotion synth` on an audio file (or
# the scene's sound strip) and keys the selected armature's head (and neck) bones with the
# synthesised rotation, respecting the bones' rest orientations (docs/blender.md).
#
# The rotation is applied as headmotion's --target-rig does (docs/formats/retarget.md): the
# head's world turn from rest is the synthesised rotation in the character's frame (Blender's
# convention: Z up, the face toward -Y, its left at +X), whatever the rolls and tilts of the
# head and neck bones. The motion is read from headmotion's CSV, so neither of Blender's BVH
# or glTF importers is involved (Debian 12's Blender 3.4 has defects in both).
import csv
import os
import shutil
import subprocess
import tempfile

import bpy
from bpy.props import BoolProperty, FloatProperty, IntProperty, StringProperty
from mathutils import Matrix, Quaternion

bl_info = {
    "name": "Head Motion from Speech (headmotion)",
    "author": "headmotion",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Object (Pose) menu > Head motion from speech",
    "description": "Keys an armature's head and neck bones with natural head motion "
                   "synthesised from speech by the headmotion command-line tool",
    "category": "Animation",
}

# The character's frame (headmotion's canonical head frame: +X its left, +Y up, +Z its face)
# in Blender's world axes.
CANONICAL_TO_WORLD = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))


def find_head(bones):
    """The head bone by headmotion's rule: 'head', else a name ending in 'head', else the
    shortest name holding 'head' that is not an end or top marker."""
    names = [b.name for b in bones]
    lower = {n: n.lower() for n in names}
    for n in names:
        if lower[n] == "head":
            return n

    def marker(n):
        return any(w in lower[n] for w in ("end", "top", "nub"))

    candidates = [n for n in names if "head" in lower[n] and not marker(n)]
    suffixed = [n for n in candidates if lower[n].endswith("head")]
    for group in (suffixed, candidates):
        if group:
            return min(group, key=len)
    return None


def find_bone(bones, name):
    for b in bones:
        if b.name.lower() == name.lower():
            return b.name
    return None


def partial(q, fraction):
    """The rotation `fraction` of the way from identity to q (same axis)."""
    q = q.copy()
    if q.w < 0:
        q.negate()
    axis, angle = q.to_axis_angle()
    return Quaternion(axis, angle * fraction)


def sound_strip(scene):
    editor = scene.sequence_editor
    if not editor:
        return None
    strips = [s for s in editor.sequences_all if s.type == "SOUND"]
    return min(strips, key=lambda s: s.frame_start) if strips else None


def read_track(path):
    """Rows of headmotion's head-track CSV as (time_s, Quaternion)."""
    with open(path, newline="") as f:
        return [(float(r["time_s"]), Quaternion((float(r["qw"]), float(r["qx"]),
                                                 float(r["qy"]), float(r["qz"]))))
                for r in csv.DictReader(f)]


def key_rotations(armature, bone_name, frames, rotations):
    """Quaternion keys on one pose bone, written straight into the action's curves."""
    pose_bone = armature.pose.bones[bone_name]
    pose_bone.rotation_mode = "QUATERNION"
    if armature.animation_data is None:
        armature.animation_data_create()
    action = armature.animation_data.action
    if action is None:
        action = bpy.data.actions.new(armature.name + "_head_motion")
        armature.animation_data.action = action
    path = 'pose.bones["%s"].rotation_quaternion' % bpy.utils.escape_identifier(bone_name)
    for index in range(4):
        curve = action.fcurves.find(path, index=index)
        if curve is None:
            curve = action.fcurves.new(path, index=index, action_group=bone_name)
        first, last = frames[0], frames[-1]
        for point in [p for p in curve.keyframe_points if first <= p.co.x <= last]:
            curve.keyframe_points.remove(point, fast=True)
        start = len(curve.keyframe_points)
        curve.keyframe_points.add(len(frames))
        co = []
        for frame, q in zip(frames, rotations):
            co += [frame, q[index]]
        for k, point in enumerate(curve.keyframe_points[start:]):
            point.co = (co[2 * k], co[2 * k + 1])
            point.interpolation = "LINEAR"
        curve.update()


def apply_motion(armature, head, neck, neck_share, track, start_frame, fps):
    """Keys `head` (and `neck` with a share) so that the head's world turn from rest is each
    track rotation in the character's frame. Returns the frames keyed."""
    bones = armature.data.bones
    world = armature.matrix_world.to_quaternion()
    rest = {n: bones[n].matrix_local.to_quaternion() for n in (head, neck) if n}
    head_rotations, neck_rotations, frames = [], [], []
    to_world = CANONICAL_TO_WORLD.to_quaternion()
    previous = {}
    for time_s, q in track:
        # The turn in armature space: canonical -> Blender world -> the armature object.
        turn = world.inverted() @ to_world @ q @ to_world.inverted() @ world
        neck_turn = Quaternion()
        if neck and neck_share > 0:
            neck_turn = (world.inverted() @ to_world @ partial(q, neck_share) @
                         to_world.inverted() @ world)
            basis = rest[neck].inverted() @ neck_turn @ rest[neck]
            if "neck" in previous:
                basis.make_compatible(previous["neck"])
            previous["neck"] = basis
            neck_rotations.append(basis)
        # A bone's pose: parent pose @ (rest relative to parent) @ basis. With the parent
        # turned by neck_turn, basis = rest^-1 @ neck_turn^-1 @ turn @ rest.
        basis = rest[head].inverted() @ neck_turn.inverted() @ turn @ rest[head]
        if "head" in previous:
            basis.make_compatible(previous["head"])
        previous["head"] = basis
        head_rotations.append(basis)
        frames.append(start_frame + round(time_s * fps))
    key_rotations(armature, head, frames, head_rotations)
    if neck_rotations:
        key_rotations(armature, neck, frames, neck_rotations)
    return frames


class HeadMotionPreferences(bpy.types.AddonPreferences):
    bl_idname = __name__

    binary: StringProperty(
        name="headmotion binary", subtype="FILE_PATH", default="headmotion",
        description="Path to the headmotion command-line tool (or its name on the PATH)")
    database: StringProperty(
        name="Motion database", subtype="FILE_PATH", default="",
        description="A motion database (.hmdb); empty: headmotion's built-in one")

    def draw(self, context):
        self.layout.prop(self, "binary")
        self.layout.prop(self, "database")


class HEADMOTION_OT_from_speech(bpy.types.Operator):
    """Synthesise head motion from speech and key the selected armature's head and neck"""
    bl_idname = "headmotion.from_speech"
    bl_label = "Head motion from speech"
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(name="Audio", subtype="FILE_PATH", default="",
                             description="Speech recording; empty: the scene's sound strip")
    filter_glob: StringProperty(default="*.wav;*.flac;*.ogg;*.oga;*.opus;*.mp3;*.aif;*.aiff",
                                options={"HIDDEN"})
    use_sound_strip: BoolProperty(name="Use the scene's sound strip", default=False)
    head_bone: StringProperty(name="Head bone", default="",
                              description="Empty: found by name ('head', 'mixamorig:Head'...)")
    neck_bone: StringProperty(name="Neck bone", default="",
                              description="Empty: the head bone's parent")
    neck_share: FloatProperty(name="Neck share", default=0.3, min=0.0, max=1.0,
                              description="Part of the rotation the neck carries")
    start_frame: IntProperty(name="Start frame", default=1,
                             description="Frame where the speech starts")
    seed: IntProperty(name="Seed", default=0, min=0,
                      description="0: the best motion; other values: other plausible motion")
    intensity: FloatProperty(name="Intensity", default=1.0, min=0.0, max=10.0)

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return obj is not None and obj.type == "ARMATURE"

    def invoke(self, context, event):
        self.start_frame = context.scene.frame_start
        if sound_strip(context.scene) is not None:
            self.use_sound_strip = True
            return self.execute(context)
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def fail(self, message):
        self.report({"ERROR"}, message)
        return {"CANCELLED"}

    def execute(self, context):
        scene = context.scene
        armature = context.active_object
        preferences = context.preferences.addons[__name__].preferences
        strip = sound_strip(scene) if self.use_sound_strip or not self.filepath else None
        if strip is not None:
            audio = bpy.path.abspath(strip.sound.filepath, library=strip.sound.library)
            start_frame = int(strip.frame_start)
        elif self.filepath:
            audio = bpy.path.abspath(self.filepath)
            start_frame = self.start_frame
        else:
            return self.fail("No audio: choose a file or add a sound strip to the sequencer")
        bones = armature.data.bones
        head = find_bone(bones, self.head_bone) if self.head_bone else find_head(bones)
        if head is None:
            return self.fail("No head bone " + (repr(self.head_bone) if self.head_bone else
                                                "found by name") + " in " + armature.name)
        if self.neck_bone:
            neck = find_bone(bones, self.neck_bone)
            ancestors = [b.name for b in bones[head].parent_recursive]
            if neck is None or neck not in ancestors:
                return self.fail("Neck bone %r is not an ancestor of %s" % (self.neck_bone, head))
        else:
            neck = bones[head].parent.name if bones[head].parent else None
        binary = bpy.path.abspath(preferences.binary) if os.sep in preferences.binary else \
            shutil.which(preferences.binary)
        if not binary or not os.access(binary, os.X_OK):
            return self.fail("headmotion not found (%s): set its path in the add-on's "
                             "preferences" % preferences.binary)
        fps = scene.render.fps / scene.render.fps_base
        with tempfile.TemporaryDirectory(prefix="headmotion-") as folder:
            out = os.path.join(folder, "motion.csv")
            command = [binary, "synth", audio, "-o", out, "--fps", repr(fps), "--seed",
                       str(self.seed), "--intensity", repr(self.intensity), "--quiet"]
            if preferences.database:
                command += ["--db", bpy.path.abspath(preferences.database)]
            try:
                done = subprocess.run(command, capture_output=True, text=True, timeout=3600)
            except (OSError, subprocess.TimeoutExpired) as e:
                return self.fail("headmotion did not run: %s" % e)
            if done.returncode != 0:
                lines = done.stderr.strip().splitlines()
                return self.fail(lines[-1] if lines else "headmotion failed")
            track = read_track(out)
        if not track:
            return self.fail("headmotion wrote no frames")
        frames = apply_motion(armature, head, neck, self.neck_share, track, start_frame, fps)
        if strip is None:
            if not scene.sequence_editor:
                scene.sequence_editor_create()
            channel = 1 + max([s.channel for s in scene.sequence_editor.sequences_all] or [0])
            scene.sequence_editor.sequences.new_sound(os.path.basename(audio), audio, channel,
                                                      start_frame)
        scene.frame_start, scene.frame_end = frames[0], frames[-1]
        self.report({"INFO"}, "Keyed %s%s on %d frames (%d to %d)" % (
            head, " and " + neck if neck and self.neck_share > 0 else "", len(frames),
            frames[0], frames[-1]))
        return {"FINISHED"}


def menu(self, context):
    self.layout.operator(HEADMOTION_OT_from_speech.bl_idname)


CLASSES = (HeadMotionPreferences, HEADMOTION_OT_from_speech)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_object_animation.append(menu)
    bpy.types.VIEW3D_MT_pose.append(menu)


def unregister():
    bpy.types.VIEW3D_MT_pose.remove(menu)
    bpy.types.VIEW3D_MT_object_animation.remove(menu)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
