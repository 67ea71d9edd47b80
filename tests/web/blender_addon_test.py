# Headless test of the Blender add-on blender/artimate_bundle.py (CTest blender_addon_default):
#
#   blender -b --factory-startup --python-exit-code 1 --python blender_addon_test.py -- \
#       BUNDLE --addon blender/artimate_bundle.py --site-data SITE/data.js \
#       --expect EXPECT.json --out POSED.json
#
# Installs and enables the add-on as the preferences do (BLENDER_USER_SCRIPTS points at a
# scratch folder), imports the bundle with its operator, and checks against the bundle:
#   - the frame rate (fps / fps_base) is the manifest's, the frame range 0 .. num_frames − 1;
#   - one marker per labelled segment of the segmentation, named by its label, at its start
#     frame — the segmentation as `artimate web` wrote it from the library's reader (data.js),
#     not as the add-on parses it;
#   - one sound strip of audio.wav starting at recording time 0 and lasting the audio;
#   - the tongue moves; the posed meshes at EXPECT.json's frames go to POSED.json, which
#     `export_write_sample compare-file` checks against model.glb's own skinning.
import argparse
import json
import math
import os
import sys

import bpy


def fail(message):
    print("blender_addon_test: FAILED: " + message, file=sys.stderr)
    sys.stderr.flush()
    sys.exit(1)


def ok(message):
    print("blender_addon_test: ok   " + message)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    p = argparse.ArgumentParser()
    p.add_argument("bundle")
    p.add_argument("--addon", required=True)
    p.add_argument("--site-data", required=True)
    p.add_argument("--expect", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args(argv)
    manifest = json.load(open(os.path.join(a.bundle, "manifest.json")))
    text = open(a.site_data, encoding="utf-8").read()
    site = json.loads(text[text.index("{"):text.rindex("}") + 1])
    expect = json.load(open(a.expect))

    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.preferences.addon_install(filepath=os.path.abspath(a.addon), overwrite=True)
    bpy.ops.preferences.addon_enable(module="artimate_bundle")
    if not hasattr(bpy.ops.import_scene, "artimate_bundle"):
        fail("the add-on did not register import_scene.artimate_bundle")
    ok("installed and enabled from the preferences")
    result = bpy.ops.import_scene.artimate_bundle(filepath=os.path.join(os.path.abspath(a.bundle), "manifest.json"))
    if "FINISHED" not in result:
        fail("import returned %s" % result)
    scene = bpy.context.scene

    rate = float(manifest["frame_rate_hz"])
    fps = scene.render.fps / scene.render.fps_base
    if abs(fps - rate) > 1e-6 * rate:
        fail("scene runs at %g fps, the manifest says %g Hz" % (fps, rate))
    nf = site["num_frames"]
    if (scene.frame_start, scene.frame_end) != (0, nf - 1):
        fail("frame range %d..%d, expected 0..%d" % (scene.frame_start, scene.frame_end, nf - 1))
    ok("%g fps, frames 0..%d" % (fps, nf - 1))

    t0 = site["start_time_s"]
    want = [(s[2], int(round((s[0] - t0) * rate))) for s in site["segmentation"]["tiers"][0]["segments"] if s[2]]
    got = sorted(((m.name, m.frame) for m in scene.timeline_markers), key=lambda x: (x[1], x[0]))
    if sorted(want, key=lambda x: (x[1], x[0])) != got:
        fail("markers %s, expected %s" % (got, want))
    ok("%d markers, names and frames as the segmentation's" % len(got))

    strips = [s for s in scene.sequence_editor.sequences_all if s.type == "SOUND"]
    if len(strips) != 1:
        fail("%d sound strips, expected 1" % len(strips))
    s = strips[0]
    if os.path.abspath(bpy.path.abspath(s.sound.filepath)) != os.path.join(os.path.abspath(a.bundle), "audio.wav"):
        fail("sound strip plays %s" % s.sound.filepath)
    if s.frame_start != int(round(-t0 * rate)):
        fail("sound strip starts at frame %d, expected %d" % (s.frame_start, int(round(-t0 * rate))))
    dur = site["audio"]["duration_s"] * rate
    if abs(s.frame_final_duration - dur) > 1.5:
        fail("sound strip lasts %d frames, the audio %.1f" % (s.frame_final_duration, dur))
    ok("sound strip of audio.wav from frame %d, %d frames" % (s.frame_start, s.frame_final_duration))

    meshes = {o.name: o for o in scene.objects if o.type == "MESH"}
    out = {"blender": bpy.app.version_string, "frames": {}}
    tongue_first = None
    moved = 0.0
    for k in expect["frames"]:
        scene.frame_set(int(k))
        depsgraph = bpy.context.evaluated_depsgraph_get()
        posed = {}
        for name in expect["meshes"]:
            if name not in meshes:
                fail("no mesh object '%s' (found %s)" % (name, sorted(meshes)))
            obj = meshes[name].evaluated_get(depsgraph)
            mesh = obj.to_mesh(preserve_all_data_layers=False, depsgraph=depsgraph)
            posed[name] = [list(obj.matrix_world @ v.co) for v in mesh.vertices]
            obj.to_mesh_clear()
        out["frames"][str(k)] = posed
        t = posed.get("tongue")
        if t is not None:
            if tongue_first is None:
                tongue_first = t
            else:
                moved = max(moved, max(math.dist(p, q) for p, q in zip(t, tongue_first)))
    if moved < 1e-4:
        fail("the tongue does not move between frames %s (max %.6f m)" % (expect["frames"], moved))
    ok("the tongue moves up to %.2f mm between frames %s" % (1000 * moved, expect["frames"]))
    with open(a.out, "w") as f:
        json.dump(out, f)


try:
    main()
except SystemExit:
    raise
except Exception as e:
    import traceback
    traceback.print_exc()
    fail(str(e))
