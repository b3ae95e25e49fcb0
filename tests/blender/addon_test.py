# The Blender side of the add-on test (tests/cli/blender_test.cc, BlenderAddon.*):
#
#   BLENDER_USER_SCRIPTS=DIR blender -b --factory-startup --python addon_test.py -- \
#       ADDON.zip HEADMOTION AUDIO MODE OUT.json
#
# installs the add-on from its zip (into BLENDER_USER_SCRIPTS, a temporary folder), enables it,
# points its preferences at the headmotion binary, builds the character of rig_motion.py (neck
# and head bones tilted and rolled), selects it and runs "Head motion from speech" on AUDIO:
# MODE "file" with the file at start frame 10 and a neck share of 0.3, MODE "strip" from a
# sound strip placed at frame 25 (share 0). Dumps the head's and neck's world turns from rest
# per keyed frame (the character's frame), the scene's frame range and the sound strips.
import os
import sys

import bpy

sys.dont_write_bytecode = True  # Nothing written into the source tree.
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import rig_motion  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
addon_zip, binary, audio, mode, out_path = args[:5]

bpy.ops.preferences.addon_install(filepath=addon_zip, overwrite=True)
bpy.ops.preferences.addon_enable(module="headmotion_blender")
bpy.context.preferences.addons["headmotion_blender"].preferences.binary = binary

scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = 30, 1.0
armature = rig_motion.build_character()
armature.select_set(True)
bpy.context.view_layer.objects.active = armature

if mode == "file":
    result = bpy.ops.headmotion.from_speech(filepath=audio, start_frame=10, neck_share=0.3)
else:
    scene.sequence_editor_create()
    scene.sequence_editor.sequences.new_sound("speech", audio, 1, 25)
    result = bpy.ops.headmotion.from_speech(use_sound_strip=True, neck_share=0.0)
assert result == {"FINISHED"}, result

dump = rig_motion.turns(armature, ("head", "neck"), scene.frame_start, scene.frame_end)
dump["frame_start"], dump["frame_end"] = scene.frame_start, scene.frame_end
dump["strips"] = [{"name": s.name, "frame_start": s.frame_start, "file": s.sound.filepath}
                  for s in scene.sequence_editor.sequences_all if s.type == "SOUND"]
dump["rotation_mode"] = armature.pose.bones["head"].rotation_mode
import json  # noqa: E402
with open(out_path, "w") as out:
    json.dump(dump, out)
