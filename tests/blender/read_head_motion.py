# Imports a head-motion file written by headmotion into Blender and dumps the head's motion
# per frame as JSON, in the file's own axes (Y up), for tests/cli/blender_test.cc to compare
# with the track it wrote.
#
#   blender -b --factory-startup --python read_head_motion.py -- IN.bvh|IN.glb JOINT OUT.json FPS
#
# Imports through debian_import.py, which works around Debian 12's Blender 3.4 defects.
import json
import os
import sys

import bpy
from mathutils import Matrix

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from debian_import import import_motion_file  # noqa: E402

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


import_motion_file(path)
if path.lower().endswith(".bvh"):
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
