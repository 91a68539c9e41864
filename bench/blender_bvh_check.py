# Opens an `armtrack session export --format bvh` file in Blender (its own BVH importer) and
# compares the tip of the imported `forearm` bone, every 10th frame, with the hook tip of the
# pose CSV `armtrack arm` wrote for the same raw log (body frame; Blender's default BVH axes
# Forward −Z, Up Y turn armtrack's body (x, y, z) into Blender's (−x, −y, z)). docs/exports.md.
#   blender -b --python bench/blender_bvh_check.py -- SESSION.bvh POSES.csv
import builtins
import csv
import sys

import bpy

# Debian's Blender 3.4 runs on Python 3.11, where its BVH add-on's open(path, 'rU') fails.
_open = builtins.open
builtins.open = lambda f, mode='r', *a, **k: _open(f, mode.replace('U', ''), *a, **k)

bvh, poses = sys.argv[sys.argv.index('--') + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh, global_scale=0.01, update_scene_fps=True,
                        update_scene_duration=True)
arm = next(o for o in bpy.context.scene.objects if o.type == 'ARMATURE')
rows = list(csv.DictReader(open(poses)))
scene = bpy.context.scene
frames = scene.frame_end - scene.frame_start  # the importer adds one
if frames != len(rows):
    sys.exit(f'{bvh}: {frames} frames, {poses}: {len(rows)} poses')
worst = 0.0
for k in range(0, len(rows), 10):
    scene.frame_set(scene.frame_start + k)
    tip = arm.matrix_world @ arm.pose.bones['forearm'].tail
    r = rows[k]
    want = (-float(r['hook_x']), -float(r['hook_y']), float(r['hook_z']))
    worst = max(worst, sum((a - b) ** 2 for a, b in zip(tip, want)) ** 0.5)
print(f'blender_bvh_check: bones {[b.name for b in arm.pose.bones]}, {len(rows)} frames at '
      f'{scene.render.fps / scene.render.fps_base:.3f} fps; hook tip vs `armtrack arm`, every 10th '
      f'frame: worst {worst * 1000:.6f} mm')
sys.exit(0 if worst < 1e-3 else 1)
