# Side-by-side check with YADE (the paper's software), not part of `make test`: compress one of our
# pack states (the loose gas of bin/pack) to its p0 in YADE, with the scene of yade_scene.py and the
# contact friction set to compress.compaction_friction, the moments on (YADE's law always applies
# them), then print the porosity, the mechanical coordination number Zm = (2Nc - N1)/(Np - N0 - N1)
# and the rattlers' share of the fines' mass (fines: diameter below D50 by mass of the sample; a
# rattler has fewer than 2 contacts), to compare with bin/compress --set compress.compaction_moments=true.
#
#   yade -x -n -j1 tests/peers/yade_compress.py PACK.h5 COMPRESSED.h5
#
# COMPRESSED.h5: bin/compress's output from PACK.h5, whose stored config (law, servo, p0, compaction
# friction) the scene takes; pack's own config has no servo section.
#
# Needs the Debian packages yade and python3-h5py.
import math, os, sys

exec(open(os.path.join(os.path.dirname(os.path.abspath(sys.argv[0])), 'yade_scene.py')).read())
src = sys.argv[1]
cfg = build_scene(src, cfg_src=sys.argv[2])
for m in O.materials:
    m.frictionAngle = math.radians(cfg['compress']['compaction_friction'])
O.run(int(cfg['compress'].get('max_cycles', 5000000)), True)
radii = [b.shape.radius for b in O.bodies]
contacts = [0] * len(radii)
nc = 0
for i in O.interactions:
    if i.isReal:
        contacts[i.id1] += 1
        contacts[i.id2] += 1
        nc += 1
mass = sorted((r ** 3, r) for r in radii)
half, acc, d50r = 0.5 * sum(m for m, _ in mass), 0.0, mass[-1][1]
for m, r in mass:
    acc += m
    if acc >= half:
        d50r = r
        break
fines = [k for k, r in enumerate(radii) if r < d50r]
rattler = sum(radii[k] ** 3 for k in fines if contacts[k] < 2) / sum(radii[k] ** 3 for k in fines)
n0 = sum(1 for c in contacts if c == 0)
n1 = sum(1 for c in contacts if c == 1)
solid = sum(4.0 / 3.0 * math.pi * r ** 3 for r in radii)
print("YADE compress of %s at %.1f deg: n %.4f, Zm %.3f, rattlers %.1f %% of the fines' mass, %d cycles"
      % (src, cfg['compress']['compaction_friction'], 1 - solid / O.cell.volume, (2 * nc - n1) / (len(radii) - n0 - n1),
         100 * rattler, O.iter))
