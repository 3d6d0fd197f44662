"""Headless Blender check that a choreo BVH imports: the armature's bone count and frame range.

Run: blender -b --factory-startup --python-exit-code 1 --python tools/blender_import_bvh.py -- FILE.bvh BONES FRAMES
Prints one line "blender-bvh: ok ..." and exits 0, or raises (exit 1 with --python-exit-code 1).

Debian's Blender 3.4 BVH importer opens the file with mode 'rU', which its Python 3.11 rejects, so
builtins.open is wrapped to drop the 'U' flag before the importer runs.
"""
import builtins
import sys

import bpy

_open = builtins.open


def _open_without_u(file, mode="r", *args, **kwargs):
    if isinstance(mode, str) and "U" in mode:
        mode = mode.replace("U", "") or "r"
    return _open(file, mode, *args, **kwargs)


builtins.open = _open_without_u


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 3:
        raise SystemExit("usage: ... -- FILE.bvh BONES FRAMES")
    path, bones, frames = argv[0], int(argv[1]), int(argv[2])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    result = bpy.ops.import_anim.bvh(filepath=path, frame_start=1, use_fps_scale=False,
                                     update_scene_fps=True, update_scene_duration=True)
    if "FINISHED" not in result:
        raise RuntimeError("BVH import did not finish: %s" % result)
    arms = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    if len(arms) != 1:
        raise RuntimeError("expected one armature, found %d" % len(arms))
    arm = arms[0]
    n_bones = len(arm.data.bones)
    action = arm.animation_data.action if arm.animation_data else None
    if action is None:
        raise RuntimeError("the armature has no animation")
    first, last = (int(round(x)) for x in action.frame_range)
    scene = bpy.context.scene
    print("blender-bvh: bones=%d frames=%d..%d scene=%d..%d fps=%s" %
          (n_bones, first, last, scene.frame_start, scene.frame_end, scene.render.fps))
    if n_bones != bones:
        raise RuntimeError("bone count %d, expected %d" % (n_bones, bones))
    if (first, last) != (1, frames):
        raise RuntimeError("frame range %d..%d, expected 1..%d" % (first, last, frames))
    if scene.render.fps != 80:
        raise RuntimeError("scene fps %s, expected 80" % scene.render.fps)
    print("blender-bvh: ok")


main()
