# Imports a head-motion file written by headmotion into Blender and dumps the head's motion
# per frame as JSON, in the file's own axes (Y up), for tests/cli/blender_test.cc to compare
# with the track it wrote.
#
#   blender -b --factory-startup --python read_head_motion.py -- IN.bvh|IN.glb JOINT OUT.json FPS
#
# Works around two defects of Debian 12's Blender 3.4 with its Python 3.11 and NumPy 1.24:
# the BVH importer opens files with mode 'rU' (gone since Python 3.11), and the glTF mesh
# importer uses numpy.bool (gone since NumPy 1.24).
import builtins
import json
import sys

import bpy
from mathutils import Matrix

args = sys.argv[sys.argv.index("--") + 1:]
path, joint, out_path, fps = args[0], args[1], args[2], int(args[3])

# Blender is Z-up: both importers map a file's (x, y, z) to Blender's (x, -z, y).
FILE_TO_BLENDER = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))
TO_FILE = FILE_TO_BLENDER.transposed()

for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj)
scene = bpy.context.scene
scene.render.fps = fps
scene.render.fps_base = 1.0

result = {"file": path, "rotations_wxyz": [], "translations": []}


def dump(matrix):
    q = matrix.to_quaternion()
    result["rotations_wxyz"].append([q.w, q.x, q.y, q.z])


if path.lower().endswith(".bvh"):
    real_open = builtins.open

    def open_without_ru(file, mode="r", *rest, **options):
        return real_open(file, "r" if mode == "rU" else mode, *rest, **options)

    builtins.open = open_without_ru
    try:
        bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True,
                                update_scene_duration=True)
    finally:
        builtins.open = real_open
    armature = next(o for o in bpy.data.objects if o.type == "ARMATURE")
    bone = armature.pose.bones[joint]
    rest = (armature.matrix_world @ armature.data.bones[joint].matrix_local).to_3x3()
    first, last = (int(round(f)) for f in armature.animation_data.action.frame_range)
    result["importer"] = "bvh"
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        pose = (armature.matrix_world @ bone.matrix).to_3x3()
        dump(TO_FILE @ (pose @ rest.inverted()) @ FILE_TO_BLENDER)
        result["translations"].append(list(TO_FILE @ bone.head))
else:
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool
    bpy.ops.import_scene.gltf(filepath=path)
    head = bpy.data.objects[joint]
    first, last = (int(round(f)) for f in head.animation_data.action.frame_range)
    result["importer"] = "gltf"
    result["parent"] = head.parent.name if head.parent else None
    for frame in range(first, last + 1):
        scene.frame_set(frame)
        dump(TO_FILE @ head.matrix_world.to_3x3() @ FILE_TO_BLENDER)
        result["translations"].append(list(TO_FILE @ head.matrix_world.translation))

result["fps"] = scene.render.fps / scene.render.fps_base
result["first_frame"] = first
result["last_frame"] = last
with open(out_path, "w") as out:
    json.dump(result, out)
