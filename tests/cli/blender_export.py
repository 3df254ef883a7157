"""Runs inside headless Blender: imports a glTF file and writes it again as Collada and FBX (Blender's own
exporters), for export_roundtrip.py to read back through RigTransfer's importer.

usage: blender -b --factory-startup -P blender_export.py -- IN.gltf OUT.dae OUT.fbx
"""
import sys

import bpy
import numpy as np

if not hasattr(np, "bool"):  # Debian's glTF add-on still uses np.bool
    np.bool = bool

source, dae, fbx = sys.argv[sys.argv.index("--") + 1:][:3]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=source)
bpy.ops.wm.collada_export(filepath=dae)
bpy.ops.export_scene.fbx(filepath=fbx)
