# Blender side of the rig benchmark (bench/run_rig_bench.sh): builds the rig of
# bench/rig_bench.cpp through Blender's Python API and times its evaluation.
#   blender -b --factory-startup -noaudio [-t 1] --python bench/blender_rig_bench.py -- \
#       RIG.json [--frames N] [--warmup N]
# RIG.json comes from `rig_bench --export-blender RIG.json`: the 20,000-vertex default tongue
# (metres, model frame = Blender's: x forward, y left, z up), the default armature (7 bones,
# root TRoot) and per-frame IK targets and jaw motion of a SIMULATED session.
#
# The rig, as the 2012 paper built it in Blender:
#   - the tongue mesh and an armature with one bone per edge of the .dot (connected chains);
#   - automatic weights: parent_set(type='ARMATURE_AUTO'), Blender's bone heat — timed;
#   - one empty per target node, keyframed at every frame to its target position;
#   - per bone a Stretch To constraint (volume XZ) to its node's empty; per leaf bone an IK
#     constraint to its empty over its chain to the root; the armature object keyframed with
#     the jaw's motion (the root node is attached to the jaw);
#   - the armature modifier (from parenting) deforms the mesh.
# Per frame it times scene.frame_set(f) (animation, constraints, IK, armature deform) and
# then reading the evaluated mesh's vertex coordinates (to_mesh + foreach_get), i.e. what
# Artimate's IK + LBS produces. Prints one line "BLENDER_RESULT {json}".
import json
import statistics
import sys
import time

import bpy
import mathutils
import numpy as np


def args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if not argv:
        raise SystemExit("usage: blender -b --python blender_rig_bench.py -- RIG.json [--frames N] [--warmup N]")
    opts = {"file": argv[0], "frames": 400, "warmup": 20}
    i = 1
    while i < len(argv):
        if argv[i] in ("--frames", "--warmup") and i + 1 < len(argv):
            opts[argv[i][2:]] = int(argv[i + 1])
            i += 2
        else:
            raise SystemExit("unknown option " + argv[i])
    return opts


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)


def make_mesh(d):
    verts = np.asarray(d["vertices"], dtype=np.float64).reshape(-1, 3)
    faces = np.asarray(d["faces"], dtype=np.int64).reshape(-1, 3)
    me = bpy.data.meshes.new("tongue")
    me.vertices.add(len(verts))
    me.vertices.foreach_set("co", verts.astype(np.float32).ravel())
    me.loops.add(faces.size)
    me.loops.foreach_set("vertex_index", faces.astype(np.int32).ravel())
    me.polygons.add(len(faces))
    me.polygons.foreach_set("loop_start", (np.arange(len(faces)) * 3).astype(np.int32))
    me.polygons.foreach_set("loop_total", np.full(len(faces), 3, dtype=np.int32))
    me.update(calc_edges=True)
    me.validate()
    obj = bpy.data.objects.new("tongue", me)
    bpy.context.scene.collection.objects.link(obj)
    return obj, verts


def make_armature(d):
    arm = bpy.data.armatures.new("armature")
    obj = bpy.data.objects.new("armature", arm)
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    obj.select_set(True)
    bpy.ops.object.mode_set(mode="EDIT")
    bones = {}
    for b in d["bones"]:
        eb = arm.edit_bones.new(b["name"])
        eb.head = b["head"]
        eb.tail = b["tail"]
        if b["parent"]:
            eb.parent = bones[b["parent"]]
            eb.use_connect = (eb.parent.tail - eb.head).length < 1e-9
        bones[b["name"]] = eb
    bpy.ops.object.mode_set(mode="OBJECT")
    return obj


def keyframe(obj, path, index, values):
    """Keyframes obj.<path>[index] at frames 1..n with `values`, LINEAR, in one go."""
    if obj.animation_data is None:
        obj.animation_data_create()
    if obj.animation_data.action is None:
        obj.animation_data.action = bpy.data.actions.new(obj.name + "_action")
    fc = obj.animation_data.action.fcurves.new(path, index=index)
    n = len(values)
    fc.keyframe_points.add(n)
    co = np.empty(2 * n, dtype=np.float32)
    co[0::2] = np.arange(1, n + 1)
    co[1::2] = values
    fc.keyframe_points.foreach_set("co", co)
    fc.keyframe_points.foreach_set("interpolation", np.full(n, 1, dtype=np.int32))  # LINEAR
    fc.update()


def main():
    o = args()
    d = json.load(open(o["file"]))
    frames = d["frames"]
    scene = bpy.context.scene
    clear_scene()
    mesh_obj, rest = make_mesh(d)
    arm_obj = make_armature(d)

    # Automatic weights (bone heat), timed.
    bpy.ops.object.select_all(action="DESELECT")
    mesh_obj.select_set(True)
    arm_obj.select_set(True)
    bpy.context.view_layer.objects.active = arm_obj
    t0 = time.perf_counter()
    c0 = time.process_time()
    bpy.ops.object.parent_set(type="ARMATURE_AUTO")
    heat_wall = time.perf_counter() - t0
    heat_cpu = time.process_time() - c0
    unweighted = sum(1 for v in mesh_obj.data.vertices if not any(g.weight > 0 for g in v.groups))

    # Targets: one empty per node with a target, keyframed.
    nodes = sorted({n for f in frames for n in f["targets"]})
    empties = {}
    for n in nodes:
        e = bpy.data.objects.new("target_" + n, None)
        scene.collection.objects.link(e)
        empties[n] = e
        last = next(f["targets"][n] for f in frames if n in f["targets"])
        track = []
        for f in frames:  # a frame without this target holds the previous position
            last = f["targets"].get(n, last)
            track.append(last)
        for axis in range(3):
            keyframe(e, "location", axis, [p[axis] for p in track])
    # The jaw's motion on the armature object (the root node follows the jaw).
    arm_obj.rotation_mode = "QUATERNION"
    locs, quats, scales = [], [], []
    for f in frames:
        m = mathutils.Matrix([f["jaw"][4 * r:4 * r + 4] for r in range(4)])
        loc, rot, sca = m.decompose()
        locs.append(loc)
        quats.append(rot)
        scales.append(sca)
    for axis in range(3):
        keyframe(arm_obj, "location", axis, [v[axis] for v in locs])
        keyframe(arm_obj, "scale", axis, [v[axis] for v in scales])
    for axis in range(4):
        keyframe(arm_obj, "rotation_quaternion", axis, [q[axis] for q in quats])

    # Constraints: IK on the leaves over their chain, Stretch To (volume XZ) on every bone.
    children = {b["name"]: [] for b in d["bones"]}
    parent = {b["name"]: b["parent"] for b in d["bones"]}
    for b in d["bones"]:
        if b["parent"]:
            children[b["parent"]].append(b["name"])
    for b in d["bones"]:
        name = b["name"]
        if name not in empties or b["is_fixed"]:
            continue
        pb = arm_obj.pose.bones[name]
        if not children[name]:
            depth, p = 1, parent[name]
            while p:
                depth, p = depth + 1, parent[p]
            ik = pb.constraints.new("IK")
            ik.target = empties[name]
            ik.chain_count = depth
        st = pb.constraints.new("STRETCH_TO")
        st.target = empties[name]
        st.volume = "VOLUME_XZX"

    scene.frame_start = 1
    scene.frame_end = len(frames)
    buf = np.empty(3 * len(rest), dtype=np.float32)

    def evaluate(frame):
        t0 = time.perf_counter()
        c0 = time.process_time()
        scene.frame_set(frame)
        t1 = time.perf_counter()
        dg = bpy.context.evaluated_depsgraph_get()
        ev = mesh_obj.evaluated_get(dg)
        me = ev.to_mesh()
        me.vertices.foreach_get("co", buf)
        ev.to_mesh_clear()
        return time.perf_counter() - t0, time.process_time() - c0, t1 - t0

    n = min(o["frames"], len(frames) - o["warmup"] - 1)
    for f in range(1, o["warmup"] + 1):
        evaluate(f)
    walls, cpus, sets = [], [], []
    moved = 0.0
    for f in range(o["warmup"] + 1, o["warmup"] + 1 + n):
        w, c, s = evaluate(f)
        walls.append(w)
        cpus.append(c)
        sets.append(s)
        # Deformed vertices (object space of the mesh, which is parented to the armature).
        moved = max(moved, float(np.abs(buf.reshape(-1, 3) - rest).max()))
    result = {
        "blender": bpy.app.version_string,
        "threads": scene.render.threads if scene.render.threads_mode == "FIXED" else "auto",
        "vertices": len(rest),
        "bones": len(d["bones"]),
        "frames_timed": n,
        "bone_heat_wall_s": heat_wall,
        "bone_heat_cpu_s": heat_cpu,
        "bone_heat_unweighted_vertices": unweighted,
        "frame_wall_median_s": statistics.median(walls),
        "frame_wall_mean_s": statistics.fmean(walls),
        "frame_cpu_mean_s": statistics.fmean(cpus),
        "frame_set_wall_median_s": statistics.median(sets),
        "max_vertex_motion_m": moved,
    }
    print("BLENDER_RESULT " + json.dumps(result), flush=True)


main()
