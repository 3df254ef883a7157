"""Runs inside headless Blender: imports one file and prints what Blender made of it as JSON.

usage: blender -b --factory-startup -P blender_roundtrip.py -- FILE OUT.json [REQUESTS.json]
"rest": the skinned rest shape (every bone at rest). REQUESTS.json: {"clips": {"walk": [0.0, 0.5]}} - skinned world positions at those times (seconds) of each clip
(the armature's action set to the clip, every bone reset first). Positions are given back in RigTransfer's
frame (Y up): Blender's importers turn Y-up files to Z-up, (x, y, z) -> (x, -z, y).
"""
import json
import sys

import bpy
import numpy as np

if not hasattr(np, "bool"):  # Debian's glTF add-on still uses np.bool
    np.bool = bool

argv = sys.argv[sys.argv.index("--") + 1:]
path, out_path = argv[0], argv[1]
requests = json.load(open(argv[2])) if len(argv) > 2 else {}

bpy.ops.wm.read_factory_settings(use_empty=True)
ext = path.lower().rsplit(".", 1)[-1]
if ext in ("glb", "gltf"):
    bpy.ops.import_scene.gltf(filepath=path)
elif ext == "dae":
    bpy.ops.wm.collada_import(filepath=path)
elif ext == "fbx":
    bpy.ops.import_scene.fbx(filepath=path, anim_offset=0.0)
else:
    raise SystemExit("unsupported extension " + ext)

scene = bpy.context.scene
fps = scene.render.fps / scene.render.fps_base
armatures = [o for o in scene.objects if o.type == "ARMATURE"]
meshes = sorted((o for o in scene.objects if o.type == "MESH"), key=lambda o: o.name)


def images(material):
    if not material or not material.use_nodes:
        return []
    return [n.image.filepath for n in material.node_tree.nodes if n.type == "TEX_IMAGE" and n.image]


def positions():
    """World positions of every mesh's evaluated vertices, Y up."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    out = {}
    for o in meshes:
        e = o.evaluated_get(depsgraph)
        m = e.to_mesh()
        w = e.matrix_world
        out[o.name] = [[p.x, p.z, -p.y] for p in (w @ v.co for v in m.vertices)]
        e.to_mesh_clear()
    return out


def reset_pose(arm):
    for pb in arm.pose.bones:
        pb.location = (0, 0, 0)
        pb.rotation_quaternion = (1, 0, 0, 0)
        pb.rotation_euler = (0, 0, 0)
        pb.scale = (1, 1, 1)


result = {
    "fps": fps,
    "joints": [b.name for a in armatures for b in a.data.bones],
    "actions": [{"name": a.name, "start": a.frame_range[0], "end": a.frame_range[1],
                 "bones": sorted({f.data_path.split('"')[1] for f in a.fcurves if f.data_path.startswith("pose.bones[")})}
                for a in bpy.data.actions],
    "meshes": [{
        "name": o.name, "data": o.data.name, "vertices": len(o.data.vertices),
        "materials": [m.name for m in o.data.materials if m],
        "images": [i for m in o.data.materials for i in images(m)],
        "skinned": any(mod.type == "ARMATURE" and mod.object for mod in o.modifiers),
        "groups": len(o.vertex_groups),
    } for o in meshes],
}
# The rest shape through the skin: every bone at its rest pose, no action (the armature's REST display would
# leave a skinned mesh at its raw coordinates under the armature object, which the glTF importer offsets).
for a in armatures:
    if a.animation_data:
        a.animation_data.action = None
        for track in a.animation_data.nla_tracks:
            track.mute = True
    reset_pose(a)
scene.frame_set(0)
result["rest"] = positions()
result["posed"] = {}
for clip, times in requests.get("clips", {}).items():
    # glTF: "walk_Armature"; FBX: "Armature|walk|BaseLayer"; Collada: the one merged action.
    action = bpy.data.actions.get(clip) or next(
        (a for a in bpy.data.actions if a.name.startswith(clip + "_") or ("|%s|" % clip) in a.name), None)
    if action is None and ext == "dae" and len(bpy.data.actions) == 1:
        action = bpy.data.actions[0]
    if action is None or not armatures:
        continue
    arm = armatures[0]
    if arm.animation_data is None:
        arm.animation_data_create()
    for track in list(arm.animation_data.nla_tracks):  # the glTF importer stashes the other clips here
        track.mute = True
    arm.animation_data.action = action
    result["posed"][clip] = {}
    for t in times:
        reset_pose(arm)
        frame = t * fps
        scene.frame_set(int(np.floor(frame)), subframe=float(frame - np.floor(frame)))
        result["posed"][clip][str(t)] = positions()
json.dump(result, open(out_path, "w"))
