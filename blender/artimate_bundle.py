# Artimate bundle importer for Blender (3.4 and later).
#
# Imports a bundle written by `artimate compile` as a scene: model.glb (the rigged, animated
# tongue, jaw, teeth and palate, with its morph targets), audio.wav as a sound strip in sync,
# segmentation.lab as timeline markers, the frame rate and frame range from manifest.json.
#
# Install: Edit > Preferences > Add-ons > Install..., pick this file, enable "Import-Export:
# Artimate bundle"; then File > Import > Artimate bundle (manifest.json).
# Or without installing:
#     blender --python blender/artimate_bundle.py -- out/default
#     blender -b --python blender/artimate_bundle.py -- out/default --save scene.blend
#
# Frame k of the bundle's animation is Blender frame k (at time start_time_s + k / rate on the
# recording's clock, the clock of audio.wav and segmentation.lab).
#
# Licence: AGPL-3.0-or-later, as the rest of Artimate.

bl_info = {
    "name": "Artimate bundle",
    "author": "Artimate",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "File > Import > Artimate bundle (manifest.json)",
    "description": "Imports an Artimate bundle: the animated model, its audio and its segmentation",
    "category": "Import-Export",
}

import json
import math
import os
import sys

import bpy
from bpy.props import StringProperty
from bpy_extras.io_utils import ImportHelper


class BundleError(Exception):
    """A bundle that cannot be imported; the message names the file and the problem."""


def read_manifest(bundle_dir):
    path = os.path.join(bundle_dir, "manifest.json")
    if not os.path.isfile(path):
        raise BundleError("%s: missing (not an Artimate bundle folder)" % path)
    with open(path, encoding="utf-8") as f:
        try:
            manifest = json.load(f)
        except ValueError as e:
            raise BundleError("%s: not JSON (%s)" % (path, e))
    if manifest.get("format") != "artimate-bundle":
        raise BundleError("%s: \"format\" is %r, expected \"artimate-bundle\"" % (path, manifest.get("format")))
    rate = manifest.get("frame_rate_hz")
    if not isinstance(rate, (int, float)) or not rate > 0 or not math.isfinite(rate):
        raise BundleError("%s: frame_rate_hz %r is not a positive number" % (path, rate))
    return manifest


def read_lab(path):
    """Segments (start_s, end_s, label) of an Xwaves .lab (header up to '#', then
    `end colour label`, as the bundle writes it) or a three-column `start end label` file
    (HTK in 100 ns units when the times are large integers, else seconds)."""
    with open(path, encoding="utf-8") as f:
        lines = f.read().splitlines()
    segments = []
    if "#" in [l.strip() for l in lines]:
        start = 0.0
        body = lines[[l.strip() for l in lines].index("#") + 1:]
        for n, line in enumerate(body):
            fields = line.split(None, 2)
            if not fields:
                continue
            try:
                end = float(fields[0])
            except ValueError:
                raise BundleError("%s: line %d: '%s' is not `end colour label`" % (path, n + 1, line))
            segments.append((start, end, fields[2].strip() if len(fields) > 2 else ""))
            start = end
        return segments
    rows = [l.split(None, 2) for l in lines if l.strip()]
    htk = all(r[0].isdigit() and r[1].isdigit() for r in rows) and any(int(r[1]) > 100000 for r in rows)
    for r in rows:
        scale = 1e-7 if htk else 1.0
        segments.append((float(r[0]) * scale, float(r[1]) * scale, r[2].strip() if len(r) > 2 else ""))
    return segments


def _restore_numpy_bool():
    # Blender 3.4's glTF importer uses np.bool, which numpy 1.24 (Debian 12's python3-numpy)
    # removed (io_scene_gltf2/blender/imp/gltf2_blender_mesh.py): restore the alias.
    import numpy
    if "bool" not in numpy.__dict__:
        numpy.bool = bool


def import_bundle(bundle_dir, context=None):
    """Imports the bundle in `bundle_dir` into the current scene; returns a summary dict."""
    context = context or bpy.context
    bundle_dir = os.path.abspath(bundle_dir)
    if os.path.basename(bundle_dir) == "manifest.json":
        bundle_dir = os.path.dirname(bundle_dir)
    manifest = read_manifest(bundle_dir)
    glb = os.path.join(bundle_dir, "model.glb")
    if not os.path.isfile(glb):
        raise BundleError("%s: missing (the bundle's model)" % glb)
    scene = context.scene
    rate = float(manifest["frame_rate_hz"])
    start_time = float(manifest.get("start_time_s", 0.0) or 0.0)
    # Blender's frame rate is fps / fps_base with an integer fps: keyframes land on frames.
    scene.render.fps = max(1, int(round(rate)))
    scene.render.fps_base = scene.render.fps / rate

    _restore_numpy_bool()
    before = set(bpy.data.objects)
    result = bpy.ops.import_scene.gltf(filepath=glb)
    if "FINISHED" not in result:
        raise BundleError("%s: Blender's glTF importer returned %s" % (glb, result))
    imported = [o for o in bpy.data.objects if o not in before]

    num_frames = manifest.get("num_frames")
    if not isinstance(num_frames, int):
        ends = [a.frame_range[1] for a in bpy.data.actions]
        num_frames = int(round(max(ends))) + 1 if ends else 1
    scene.frame_start = 0
    scene.frame_end = num_frames - 1
    scene.frame_current = 0

    # Audio: time 0 of audio.wav is at recording time 0, i.e. Blender frame −start_time·rate.
    sound = None
    audio = os.path.join(bundle_dir, "audio.wav")
    if os.path.isfile(audio):
        if scene.sequence_editor is None:
            scene.sequence_editor_create()
        frame0 = int(round(-start_time * rate))
        sound = scene.sequence_editor.sequences.new_sound("audio", audio, 1, frame0)
        scene.sync_mode = "AUDIO_SYNC"

    # Segmentation: a marker at the start of every labelled segment.
    markers = []
    lab = os.path.join(bundle_dir, "segmentation.lab")
    if os.path.isfile(lab):
        for s, _, label in read_lab(lab):
            if not label:
                continue
            frame = int(round((s - start_time) * rate))
            markers.append(scene.timeline_markers.new(label, frame=frame))

    scene["artimate_bundle"] = bundle_dir
    scene["artimate_frame_rate_hz"] = rate
    scene["artimate_start_time_s"] = start_time
    return {"objects": [o.name for o in imported], "frames": num_frames, "fps": rate,
            "sound": sound.name if sound else None, "markers": len(markers)}


class ImportArtimateBundle(bpy.types.Operator, ImportHelper):
    """Import an Artimate bundle (pick its manifest.json): model, audio, segmentation"""
    bl_idname = "import_scene.artimate_bundle"
    bl_label = "Import Artimate bundle"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".json"
    filter_glob: StringProperty(default="manifest.json", options={"HIDDEN"})

    def execute(self, context):
        try:
            summary = import_bundle(os.path.dirname(self.filepath) if self.filepath.endswith(".json")
                                    else self.filepath, context)
        except BundleError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, "Artimate bundle: %d objects, %d frames at %g Hz, %d markers%s" % (
            len(summary["objects"]), summary["frames"], summary["fps"], summary["markers"],
            ", audio" if summary["sound"] else ""))
        return {"FINISHED"}


def menu_import(self, context):
    self.layout.operator(ImportArtimateBundle.bl_idname, text="Artimate bundle (manifest.json)")


def register():
    bpy.utils.register_class(ImportArtimateBundle)
    bpy.types.TOPBAR_MT_file_import.append(menu_import)


def unregister():
    bpy.types.TOPBAR_MT_file_import.remove(menu_import)
    bpy.utils.unregister_class(ImportArtimateBundle)


def _main(argv):
    # blender [-b] --python artimate_bundle.py -- BUNDLE [--save FILE.blend]
    import argparse
    p = argparse.ArgumentParser(prog="artimate_bundle.py")
    p.add_argument("bundle", help="bundle folder (or its manifest.json)")
    p.add_argument("--save", help="save the scene to this .blend file")
    p.add_argument("--keep-scene", action="store_true", help="import into the startup scene")
    a = p.parse_args(argv)
    if not a.keep_scene:
        bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        summary = import_bundle(a.bundle)
    except BundleError as e:
        print("artimate_bundle: error: %s" % e, file=sys.stderr)
        sys.exit(1)
    print("artimate_bundle: imported %s: %s" % (a.bundle, json.dumps(summary)))
    if a.save:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(a.save))


if __name__ == "__main__":
    if "--" in sys.argv:
        _main(sys.argv[sys.argv.index("--") + 1:])
    else:
        register()
