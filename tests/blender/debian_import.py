# Imports a BVH or glTF/GLB file into Debian 12's Blender 3.4, working around its two defects
# with Python 3.11 and NumPy 1.24: the BVH importer opens files with mode 'rU' (gone since
# Python 3.11), and the glTF mesh importer uses numpy.bool (gone since NumPy 1.24). Shared by
# read_head_motion.py and rig_motion.py, which put this folder on sys.path.
import builtins

import bpy


def import_motion_file(path):
    """Imports `path` with Blender's own BVH or glTF importer, by its extension."""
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
    else:
        import numpy
        if "bool" not in numpy.__dict__:
            numpy.bool = bool
        bpy.ops.import_scene.gltf(filepath=path)
