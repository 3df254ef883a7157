# Blender's Data Transfer of skin weights, the peer of rigtransfer-bench-transfer --blender (issue 13).
# Headless: blender -b --factory-startup --python-exit-code 1 -P bench/blender_data_transfer.py -- SOURCE.glb TARGET.obj OUT.glb
# Imports the rigged source (glTF) and the static target (OBJ), gives the target the source's vertex groups,
# transfers their weights with a Data Transfer modifier (nearest face, interpolated: Blender's usual choice
# for a new mesh), applies it, parents the target to the source's armature (Armature modifier) and writes a
# .glb. Weights only: the skeleton is the source's, not fitted to the target. Prints
# "RT_BLENDER transfer_seconds=S" (vertex groups + modifier apply) and the other steps' times.
import sys
import time

import numpy as np

np.bool = bool  # Debian's glTF add-on still uses the alias NumPy removed
import bpy  # noqa: E402

argv = sys.argv[sys.argv.index("--") + 1:]
if len(argv) != 3:
    sys.exit("usage: blender -b -P blender_data_transfer.py -- SOURCE.glb TARGET.obj OUT.glb")
source_path, target_path, out_path = argv

t0 = time.perf_counter()
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=source_path)
armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
armature.data.pose_position = "REST"
sources = [o for o in bpy.context.scene.objects if o.type == "MESH"]
bpy.ops.object.select_all(action="DESELECT")
bpy.ops.wm.obj_import(filepath=target_path)
target = next(o for o in bpy.context.selected_objects if o.type == "MESH")
t1 = time.perf_counter()

bpy.ops.object.select_all(action="DESELECT")
if len(sources) > 1:  # one source surface, as RigTransfer welds all meshes into one
    for o in sources:
        o.select_set(True)
    bpy.context.view_layer.objects.active = sources[0]
    bpy.ops.object.join()
source = sources[0]
for group in source.vertex_groups:
    target.vertex_groups.new(name=group.name)
bpy.context.view_layer.objects.active = target
mod = target.modifiers.new("weights", "DATA_TRANSFER")
mod.object = source
mod.use_object_transform = True
mod.use_vert_data = True
mod.data_types_verts = {"VGROUP_WEIGHTS"}
mod.vert_mapping = "POLYINTERP_NEAREST"
mod.layers_vgroup_select_src = "ALL"
mod.layers_vgroup_select_dst = "NAME"
bpy.ops.object.modifier_apply(modifier=mod.name)
t2 = time.perf_counter()

target.parent = armature
target.matrix_parent_inverse = armature.matrix_world.inverted()  # keep the target where it is
rig = target.modifiers.new("armature", "ARMATURE")
rig.object = armature
bpy.ops.object.select_all(action="DESELECT")
for o in sources:
    if o.name in bpy.data.objects:
        bpy.data.objects.remove(o, do_unlink=True)
bpy.ops.export_scene.gltf(filepath=out_path, export_format="GLB", export_animations=False)
t3 = time.perf_counter()
print("RT_BLENDER import_seconds=%.3f" % (t1 - t0))
print("RT_BLENDER transfer_seconds=%.3f" % (t2 - t1))
print("RT_BLENDER export_seconds=%.3f" % (t3 - t2))
print("RT_BLENDER target_vertices=%d" % len(target.data.vertices))
