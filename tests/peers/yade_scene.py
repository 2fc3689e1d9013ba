# The YADE scene of one of our state files, shared by the side-by-side scripts of this folder (run
# inside YADE: they exec this file in their own namespace, where O, sphere, ... are defined).
# build_scene(path) sets up YADE's periodic cell, spheres, the same contact law (linear normal and
# shear springs, Coulomb friction, rolling resistance capped at eta_r min(R1, R2) |Fn|, the twisting
# spring of dem.twisting_stiffness or none), Cundall damping and the stress servo at the lineage's
# p0, with the parameters read from the state's stored config (or from the state cfg_src, for a
# state such as pack's whose config has no servo section); it returns that config.
# Written for this project; YADE's own scripts are not used.
import h5py, json, math


def build_scene(src, servo_done_hook='O.pause()', cfg_src=None):
    with h5py.File(cfg_src or src) as f:
        cfg = json.loads(f['parameters/config'][()])
    with h5py.File(src) as f:
        edges = f['cell/edges'][()]
        centres = f['particles/soil/position/value'][0]
        radii = f['particles/soil/radius'][()]
    dem, servo = cfg['dem'], cfg['servo']
    p0 = cfg['compress']['pressure']
    O.periodic = True
    O.cell.hSize = Matrix3(edges[0], 0, 0, 0, edges[1], 0, 0, 0, edges[2])
    mat = O.materials.append(CohFrictMat(
        young=dem['young_modulus'], poisson=dem['stiffness_ratio'], frictionAngle=math.radians(dem['friction_angle']),
        density=dem['density'], isCohesive=False, momentRotationLaw=True, etaRoll=dem['rolling_friction'],
        alphaKr=dem['rolling_stiffness'], alphaKtw=dem['twisting_stiffness'], etaTwist=-1))
    for c, r in zip(centres, radii):
        O.bodies.append(sphere(Vector3(*c), float(r), material=mat))
    O.engines = [ForceResetter(), InsertionSortCollider([Bo1_Sphere_Aabb()]),
                 InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D()], [Ip2_CohFrictMat_CohFrictMat_CohFrictPhys()],
                                 [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True,
                                                                           always_use_moment_law=True)]),
                 PeriTriaxController(goal=(-p0, -p0, -p0), stressMask=7, maxUnbalanced=servo['unbalanced_tolerance'],
                                     relStressTol=servo['stress_tolerance'], maxStrainRate=(servo['max_strain_rate'],) * 3,
                                     dynCell=False, doneHook=servo_done_hook),
                 NewtonIntegrator(damping=dem['local_damping'])]
    O.dt = dem['timestep_safety'] * PWaveTimeStep()
    return cfg
