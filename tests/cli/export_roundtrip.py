#!/usr/bin/env python3
"""Issue 14: every output format read back by Assimp and by headless Blender.

A multi-mesh, textured target (resources/samples/f_dress.obj cut into an upper and a lower object with their
own materials, the upper one with a texture) gets m_naked.gltf's rig through `transfer`; the result is
converted to .glb, .gltf, .dae and .fbx. Each file must give back:
  - through RigTransfer's importer (Assimp): the same meshes (names, materials, texture, skinned), joint names
    and parents, clips and durations, and skinned positions at key times of every clip within 1e-4 of the
    bounding-box diagonal;
  - through Blender: the same joint names and meshes (names, materials, the texture), the rest shape, and
    (glTF, FBX) an action per clip with its duration and the same skinned positions at key times. Blender's
    Collada importer merges every clip into one action, so for .dae the joints, meshes, rest shape and each
    tracked joint's channels are compared, and a one-clip .dae (single.dae) is posed like the others;
  - .glb and .gltf: 0 errors and 0 warnings from the Khronos glTF Validator (npm gltf-validator).
Five joints are renamed first (several dots, a space, a colon). Then Blender's own .dae and .fbx exports of
the result are read back here: the same joint names (Collada: exactly ours) and both meshes, skinned.
The CLI also has to say what it repaired in tests/data/rigs/keys_past_end.b3d.
usage: export_roundtrip.py CLI POSE_DUMP REPO_ROOT NODE_MODULES [BLENDER]
"""
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

CLI, DUMP, ROOT, NODE_MODULES = sys.argv[1:5]
BLENDER = sys.argv[5] if len(sys.argv) > 5 and not sys.argv[5].endswith("NOTFOUND") else ""
BLENDER = BLENDER or shutil.which("blender") or ""  # configured before Blender was installed
HERE = os.path.dirname(os.path.abspath(__file__))
FORMATS = [".glb", ".gltf", ".dae", ".fbx"]
failures = []
RENAMES = {"hip": "mixamorig:Hips", "spine": "spine 01", "arm_L": "upper_arm.L.01", "forearm_L": "forearm.L.001",
           "hand_L": "hand.L"}


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL: " + what)
    return ok


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)
    if r.returncode != 0:
        raise SystemExit("command failed (%d): %s\n%s%s" % (r.returncode, " ".join(cmd), r.stdout[-2000:], r.stderr[-2000:]))
    return r


def png(path, rgb):
    """A 2x2 RGB PNG."""
    raw = b"".join(b"\0" + bytes(rgb) * 2 for _ in range(2))
    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def make_target(folder):
    """f_dress.obj as two objects (faces above / below the median height) with two materials."""
    lines = open(os.path.join(ROOT, "resources/samples/f_dress.obj")).read().splitlines()
    verts = [list(map(float, l.split()[1:4])) for l in lines if l.startswith("v ")]
    faces = [l for l in lines if l.startswith("f ")]
    other = [l for l in lines if not l.startswith(("f ", "o ", "g ", "usemtl", "mtllib", "s "))]
    def height(face):
        idx = [int(w.split("/")[0]) for w in face.split()[1:]]
        return sum(verts[i - 1][1] for i in idx) / len(idx)
    hs = sorted(height(f) for f in faces)
    median = hs[len(hs) // 2]
    upper = [f for f in faces if height(f) >= median]
    lower = [f for f in faces if height(f) < median]
    png(os.path.join(folder, "skin.png"), (200, 150, 120))
    with open(os.path.join(folder, "parts.mtl"), "w") as f:
        f.write("newmtl skin\nKd 1 1 1\nmap_Kd skin.png\n\nnewmtl cloth\nKd 0.2 0.3 0.8\n")
    with open(os.path.join(folder, "parts.obj"), "w") as f:
        f.write("mtllib parts.mtl\n" + "\n".join(other) + "\n")
        f.write("o dress_top\nusemtl skin\n" + "\n".join(upper) + "\n")
        f.write("o dress_skirt\nusemtl cloth\n" + "\n".join(lower) + "\n")
    # The sample markers as position-only pairs (the documented form for a target whose indices changed).
    markers = json.load(open(os.path.join(ROOT, "tests/data/markers/m_naked_to_f_dress.json")))
    for p in markers["pairs"]:
        p["target"] = -1
    json.dump(markers, open(os.path.join(folder, "markers.json"), "w"))
    return os.path.join(folder, "parts.obj")


def blender_env():
    """Blender takes its Python home from the python3 first on PATH: a pyenv shim there hides Debian's numpy."""
    path = [d for d in os.environ.get("PATH", "").split(os.pathsep) if ".pyenv" not in d]
    env = dict(os.environ, PATH=os.pathsep.join(["/usr/bin"] + path))
    return {k: v for k, v in env.items() if not k.startswith("PYENV")}


def blender_files_read_back(folder, result, ref):
    """Blender's own Collada and FBX exports of the result, read by RigTransfer: the joints keep their names
    (Collada: the name attributes, not Blender's ids such as Armature_upper_arm_L_01) and the meshes theirs."""
    dae, fbx = os.path.join(folder, "blender_out.dae"), os.path.join(folder, "blender_out.fbx")
    run([BLENDER, "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1", "-P",
         os.path.join(HERE, "blender_export.py"), "--", result, dae, fbx], env=blender_env())
    for path in (dae, fbx):
        label = "blender-written " + os.path.basename(path)
        got = dump(path, {})
        names = {j["name"] for j in got["joints"]}
        check(set(RENAMES.values()) <= names, "%s: joints %s" % (label, sorted(set(RENAMES.values()) - names)))
        if path == dae:  # every joint, the unweighted root joints beside the skinned meshes too (FBX adds _end leaves)
            check(names == {j["name"] for j in ref["joints"]}, "%s: joints differ: %s" %
                  (label, sorted(names ^ {j["name"] for j in ref["joints"]})))
        check(sorted(m["name"] for m in got["meshes"]) == ["dress_skirt", "dress_top"], "%s: meshes %s" % (label, got["meshes"]))
        check(all(m["skinned"] for m in got["meshes"]), "%s: every mesh skinned" % label)
        print("%s: %d joints, %d clips, meshes %s" % (label, len(names), len(got["clips"]), [m["name"] for m in got["meshes"]]))


def dump(path, requests):
    req = os.path.join(os.path.dirname(path), "requests.json")
    json.dump(requests, open(req, "w"))
    return json.loads(run([DUMP, path, req]).stdout)


def nearest_map(points, reference, tolerance):
    """For each point the index of the reference point at the same place (brute force, numpy-free)."""
    cell = tolerance * 10
    grid = {}
    for i, p in enumerate(reference):
        grid.setdefault(tuple(int(math.floor(c / cell)) for c in p), []).append(i)
    out = []
    for p in points:
        key = tuple(int(math.floor(c / cell)) for c in p)
        best, best_d = -1, tolerance
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for i in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), []):
                        d = math.dist(p, reference[i])
                        if d <= best_d:
                            best, best_d = i, d
        out.append(best)
    return out


def compare_positions(label, rest, posed, ref_rest, ref_posed, tolerance):
    """rest/posed: {mesh: [[x,y,z]]} of the re-read file; vertices matched to ours by rest position."""
    worst = 0.0
    for mesh, points in rest.items():
        if not check(mesh in ref_rest, "%s: mesh %s is not in the result" % (label, mesh)):
            continue
        m = nearest_map(points, ref_rest[mesh], tolerance)
        unmatched = sum(1 for i in m if i < 0)
        check(unmatched == 0, "%s: %d of %d rest vertices of %s have no counterpart" % (label, unmatched, len(m), mesh))
        if posed is None:
            continue
        for v, i in enumerate(m):
            if i >= 0:
                worst = max(worst, math.dist(posed[mesh][v], ref_posed[mesh][i]))
    check(worst <= tolerance, "%s: skinned positions differ by %.3g (limit %.3g)" % (label, worst, tolerance))
    return worst


def posed_at(posed, clip, t):
    for key, value in posed.get(clip, {}).items():
        if abs(float(key) - t) < 1e-9:
            return value
    return None


def validate_gltf(files):
    if not os.path.isfile(os.path.join(NODE_MODULES, "gltf-validator", "package.json")):
        # scripts/setup-debian.sh installs it; a build tree set up before that installs it here.
        run(["npm", "install", "--silent", "--no-audit", "--no-fund", "--prefix", os.path.dirname(NODE_MODULES),
             "gltf-validator@2.0.0-dev.3.10"])
    out = run(["node", os.path.join(ROOT, "tests/tools/gltf_validate.js"), NODE_MODULES] + files).stdout
    for line in out.splitlines():
        r = json.loads(line)
        name = os.path.basename(r["file"])
        print("validator %s: %d errors, %d warnings, %d infos %s" % (name, r["errors"], r["warnings"], r["infos"],
                                                                   [(m["code"], m["pointer"]) for m in r["messages"]]))
        check(r["errors"] == 0 and r["warnings"] == 0, "%s: validator reports %s" % (name, r["messages"][:5]))
        # The textured mesh's TEXCOORD_0 is used: its material has the texture.
        check(not any(m["code"] == "UNUSED_OBJECT" and "/meshes/0/" in m["pointer"] for m in r["messages"]),
              "%s: the textured mesh's texture coordinates are unused" % name)


def repairs_are_said():
    """The CLI says what the tolerant import repaired (tests/data/rigs/keys_past_end.b3d)."""
    b3d = os.path.join(ROOT, "tests/data/rigs/keys_past_end.b3d")
    r = run([CLI, "inspect", b3d])
    check("repaired: clip" in r.stderr and "extended" in r.stderr, "inspect does not say the repair: " + r.stderr)


def main():
    repairs_are_said()
    with tempfile.TemporaryDirectory() as folder:
        target = make_target(folder)
        result = os.path.join(folder, "result.glb")
        run([CLI, "transfer", "--quiet", "--source", os.path.join(ROOT, "resources/samples/m_naked.gltf"),
             "--target", target, "--markers", os.path.join(folder, "markers.json"), "-o", result])
        # Joint names that broke writers: several dots (Assimp's Collada reader split channel targets at dots),
        # a space, a namespace colon.
        staged = os.path.join(folder, "renamed.gltf")
        run([CLI, "convert", result, staged])
        doc = json.load(open(staged))
        for node in doc["nodes"]:
            node["name"] = RENAMES.get(node.get("name"), node.get("name"))
        result = os.path.join(folder, "result.gltf")
        json.dump(doc, open(result, "w"))
        outs = {}
        for ext in FORMATS:
            outs[ext] = os.path.join(folder, "out" + ext)
            run([CLI, "convert", result, outs[ext]])
        # One clip only, as Collada for Blender (whose Collada importer merges clips into one action).
        doc["animations"] = doc["animations"][:1]
        single = os.path.join(folder, "single.gltf")
        json.dump(doc, open(single, "w"))
        outs["single.dae"] = os.path.join(folder, "single.dae")
        run([CLI, "convert", single, outs["single.dae"]])
        base = dump(result, {})
        requests = {"clips": {c["name"]: [c["keyTimes"][0], c["keyTimes"][len(c["keyTimes"]) // 2], c["keyTimes"][-1]]
                              for c in base["clips"]}}
        ref = dump(result, requests)
        tol = 1e-4 * ref["diagonal"]
        check([m["name"] for m in ref["meshes"]] == ["dress_top", "dress_skirt"], "result meshes: %s" % ref["meshes"])
        check([m["material"] for m in ref["meshes"]] == ["skin", "cloth"], "result materials: %s" % ref["meshes"])
        check(all(m["skinned"] for m in ref["meshes"]), "every mesh of the result is skinned")
        check(ref["meshes"][0]["texture"].endswith("skin.png"), "result texture: %s" % ref["meshes"][0]["texture"])
        joints = [j["name"] for j in ref["joints"]]
        check(all(n in joints for n in RENAMES.values()), "renamed joints in the result: %s" % joints[:8])
        print("result: %d meshes, %d joints, clips %s, diagonal %.3f" %
              (len(ref["meshes"]), len(joints), [(c["name"], round(c["duration"], 4)) for c in ref["clips"]], ref["diagonal"]))

        for ext in FORMATS:
            label = "assimp " + ext
            got = dump(outs[ext], requests)
            check([m["name"] for m in got["meshes"]] == [m["name"] for m in ref["meshes"]], "%s: meshes %s" % (label, got["meshes"]))
            check([m["material"] for m in got["meshes"]] == ["skin", "cloth"], "%s: materials %s" % (label, got["meshes"]))
            check(all(m["skinned"] for m in got["meshes"]), "%s: every mesh skinned" % label)
            check(got["meshes"][0]["texture"].endswith("skin.png"), "%s: texture %s" % (label, got["meshes"][0]["texture"]))
            check(got["joints"] == ref["joints"], "%s: joints or parents differ" % label)
            check([(c["name"], round(c["duration"], 3)) for c in got["clips"]] ==
                  [(c["name"], round(c["duration"], 3)) for c in ref["clips"]], "%s: clips %s" % (label, got["clips"]))
            worst = compare_positions(label + " rest", got["rest"], None, ref["rest"], None, tol)
            for clip, times in requests["clips"].items():
                for t in times:
                    worst = max(worst, compare_positions("%s %s@%.4g" % (label, clip, t), got["rest"], posed_at(got["posed"], clip, t),
                                                         ref["rest"], posed_at(ref["posed"], clip, t), tol))
            print("%s: joints %d, clips %d, worst skinned difference %.2e of the diagonal" %
                  (label, len(got["joints"]), len(got["clips"]), worst / ref["diagonal"]))

        validate_gltf([outs[".glb"], outs[".gltf"]])

        check(bool(BLENDER), "Blender is not installed (scripts/setup-debian.sh installs it)")
        first = ref["clips"][0]["name"]
        tracked = ref["clips"][0]["trackedJoints"]
        for ext in FORMATS + ["single.dae"] if BLENDER else []:
            label = "blender " + ext
            req = os.path.join(folder, "blender_requests.json")
            if ext == ".dae":
                json.dump({}, open(req, "w"))
            elif ext == "single.dae":
                json.dump({"clips": {first: requests["clips"][first]}}, open(req, "w"))
            else:
                json.dump(requests, open(req, "w"))
            out = os.path.join(folder, "blender" + ext + ".json")
            r = run([BLENDER, "-b", "--factory-startup", "-noaudio", "--python-exit-code", "1", "-P",
                     os.path.join(HERE, "blender_roundtrip.py"), "--", outs[ext], out, req], env=blender_env())
            if not check(os.path.isfile(out), "%s: Blender wrote nothing:\n%s%s" % (label, r.stdout[-3000:], r.stderr[-3000:])):
                continue
            got = json.load(open(out))
            check(sorted(got["joints"]) == sorted(joints), "%s: joints %s" % (label, sorted(set(got["joints"]) ^ set(joints))))
            names = [m["data"] for m in got["meshes"]]
            check(sorted(names) == sorted(["dress_top", "dress_skirt"]), "%s: meshes %s" % (label, names))
            by_name = {m["data"]: m for m in got["meshes"]}
            top, skirt = by_name.get("dress_top", {}), by_name.get("dress_skirt", {})
            check(top.get("materials") == ["skin"] and skirt.get("materials") == ["cloth"],
                  "%s: materials %s" % (label, [(m["data"], m["materials"]) for m in got["meshes"]]))
            check(any(i.endswith("skin.png") for i in top.get("images", [])), "%s: texture %s" % (label, top.get("images")))
            check(all(m["skinned"] for m in got["meshes"]), "%s: every mesh skinned" % label)
            rest = {m["data"]: got["rest"][m["name"]] for m in got["meshes"]}
            worst = compare_positions(label + " rest", rest, None, ref["rest"], None, tol)
            if ext == ".dae":
                # Blender's Collada importer merges the clips into one action; every tracked joint (dotted names
                # too) still has its channels.
                check(len(got["actions"]) == 1, "%s: %d actions" % (label, len(got["actions"])))
                animated = set(got["actions"][0]["bones"]) if got["actions"] else set()
                check(set(tracked) <= animated, "%s: joints without channels: %s" % (label, sorted(set(tracked) - animated)))
            else:
                fps = got["fps"]
                for c in ref["clips"] if ext != "single.dae" else ref["clips"][:1]:
                    action = next((a for a in got["actions"] if a["name"].startswith(c["name"] + "_") or ("|%s|" % c["name"]) in a["name"]
                                   or a["name"] == c["name"]), got["actions"][0] if ext == "single.dae" and got["actions"] else None)
                    if not check(action is not None, "%s: no action for clip %s in %s" % (label, c["name"], got["actions"])):
                        continue
                    length = (action["end"] - action["start"]) / fps
                    check(abs(length - c["keyTimes"][-1] + c["keyTimes"][0]) < 1e-3,
                          "%s: clip %s lasts %.4f s, ours %.4f s" % (label, c["name"], length, c["keyTimes"][-1] - c["keyTimes"][0]))
                for clip, times in requests["clips"].items() if ext != "single.dae" else [(first, requests["clips"][first])]:
                    posed = got["posed"].get(clip, {})
                    for t in times:
                        key = next((k for k in posed if abs(float(k) - t) < 1e-9), None)
                        if not check(key is not None, "%s: no pose for %s@%g" % (label, clip, t)):
                            continue
                        mine = {m["data"]: posed[key][m["name"]] for m in got["meshes"]}
                        worst = max(worst, compare_positions("%s %s@%.4g" % (label, clip, t), rest, mine, ref["rest"],
                                                             posed_at(ref["posed"], clip, t), tol))
            print("%s: joints %d, actions %d, worst skinned difference %.2e of the diagonal" %
                  (label, len(got["joints"]), len(got["actions"]), worst / ref["diagonal"]))
        if BLENDER:
            blender_files_read_back(folder, result, ref)
    if failures:
        print("%d failures" % len(failures))
        sys.exit(1)
    print("all round trips agree")


main()
