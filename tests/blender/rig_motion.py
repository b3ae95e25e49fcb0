# The Blender side of the target-rig tests (tests/cli/blender_test.cc):
#
#   blender -b --factory-startup --python rig_motion.py -- make OUT_DIR
#       builds a character armature whose neck and head bones are tilted and rolled (and a
#       spine, arms and a head-top marker), at rest, and exports it as OUT_DIR/rig.glb and
#       OUT_DIR/rig.bvh with Blender's own exporters;
#   blender -b --factory-startup --python rig_motion.py -- read IN.glb|IN.bvh HEAD NECK OUT.json
#       imports a file written with --target-rig and dumps, per frame, how far the head and
#       neck bones turned from their rest orientation in world space, in the character's own
#       frame (+X its left, +Y up, +Z its face) measured from the imported rest pose: the
#       rotation the test compares with the synthesised one.
#
# Works around Debian 12's Blender 3.4 defects: imports through debian_import.py, and NumPy's
# numpy.bool is restored for the glTF exporter too.
import json
import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from debian_import import import_motion_file  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]

import numpy  # noqa: E402  (the glTF add-on needs it; NumPy 1.24 dropped numpy.bool)
if "bool" not in numpy.__dict__:
    numpy.bool = bool


def clear():
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    for arm in list(bpy.data.armatures):
        bpy.data.armatures.remove(arm)


def build_character():
    """The armature, at rest, active: tilted and rolled neck and head bones."""
    clear()
    data = bpy.data.armatures.new("character")
    rig = bpy.data.objects.new("character", data)
    bpy.context.scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")

    def bone(name, head, tail, roll_deg, parent=None):
        b = data.edit_bones.new(name)
        b.head, b.tail, b.roll = Vector(head), Vector(tail), math.radians(roll_deg)
        if parent:
            b.parent = data.edit_bones[parent]
            b.use_connect = False
        return b

    # Blender's character convention: Z up, the face toward -Y, its left at +X.
    bone("hips", (0, 0, 1.0), (0, 0, 1.1), 0)
    bone("spine", (0, 0, 1.1), (0, 0, 1.45), 0, "hips")
    bone("LeftArm", (0.2, 0, 1.4), (0.5, 0, 1.4), 0, "spine")
    bone("RightArm", (-0.2, 0, 1.4), (-0.5, 0, 1.4), 0, "spine")
    # The neck leans 20 degrees forward and is rolled 90 degrees; the head is tilted back and
    # to the side and rolled -90 degrees: the rest orientations that put naive copies of a
    # rotation on the wrong axes.
    t = math.radians(20)
    bone("neck", (0, 0, 1.45), (0, -0.1 * math.sin(t), 1.45 + 0.1 * math.cos(t)), 90, "spine")
    neck_tail = data.edit_bones["neck"].tail.copy()
    bone("head", neck_tail, neck_tail + Vector((0.05, 0.06, 0.2)), -90, "neck")
    bone("head_end", neck_tail + Vector((0.05, 0.06, 0.2)), neck_tail + Vector((0.05, 0.06, 0.3)),
         0, "head")
    bpy.ops.object.mode_set(mode="OBJECT")
    return rig


def character_basis(armature):
    """The character's frame (+X its left, +Y up, +Z its face) in world axes, from its rest
    pose: left from the arms, up from the spine."""
    def point(name):
        return (armature.matrix_world @ armature.data.bones[name].matrix_local).translation

    left = (point("LeftArm") - point("RightArm")).normalized()
    up = point("neck") - point("spine")
    up = (up - left * up.dot(left)).normalized()
    return Matrix((left, up, left.cross(up))).transposed()  # Columns: the character's axes.


def turns(armature, names, first, last):
    """Per frame and bone, the world turn from rest in the character's frame (w, x, y, z)."""
    scene = bpy.context.scene
    basis = character_basis(armature)
    result = {name: [] for name in names}
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        for name in names:
            rest = armature.matrix_world @ armature.data.bones[name].matrix_local
            pose = armature.matrix_world @ armature.pose.bones[name].matrix
            turn = pose.to_3x3() @ rest.to_3x3().inverted()
            q = (basis.transposed() @ turn @ basis).to_quaternion()
            result[name].append([q.w, q.x, q.y, q.z])
    return result


def make(out_dir):
    rig = build_character()
    bpy.ops.export_scene.gltf(filepath=os.path.join(out_dir, "rig.glb"), export_format="GLB",
                              use_selection=False, export_animations=False)
    rig.select_set(True)
    bpy.ops.export_anim.bvh(filepath=os.path.join(out_dir, "rig.bvh"), frame_start=1,
                            frame_end=1, root_transform_only=False)


def import_file(path):
    clear()
    import_motion_file(path)
    return next(o for o in bpy.data.objects if o.type == "ARMATURE")


def read(path, head, neck, out_path):
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 30, 1.0
    armature = import_file(path)
    action = armature.animation_data.action
    first, last = (int(round(f)) for f in action.frame_range)
    got = turns(armature, (head, neck), first, last)
    result = {"file": path, "head": got[head], "neck": got[neck]}
    result["first_frame"], result["last_frame"] = first, last
    with open(out_path, "w") as out:
        json.dump(result, out)


if __name__ == "__main__":
    if args[0] == "make":
        make(args[1])
    else:
        read(args[1], args[2], args[3], args[4])
