# H5MD 1.1 conformance of state files (issue 12), checked with h5py, not with our reader: every rule
# of the specification and of its units module (1.0) that applies to our files. Run by
# test_h5md.sh with Debian's python3 (python3-h5py):  python3 h5md_check.py STATE.h5...
#
# The expected unit of every observable and particle array the stages write is listed here, by
# hand from the quantities' physics (lib/MODEL.md), independently of lib/observable_units.cpp; an
# observable that is not listed fails the check, so a new one must be classified.
import re
import sys

import h5py
import numpy as np

DEG = "0.017453292519943295 rad"
EXPECTED = {
    # dimensionless: counts, ratios, indices, gradients, porosities, strains, stress ratios
    **{k: None for k in """unbalanced_force porosity next_id compress_cycles gradient flow_residual hidden_spheres
       pores throats extraction_step extraction_repetition scene_min_critical_gradient throat_pore0 throat_pore1
       detach_cycles detach_flow_refreshes detached_count transport_path_blocked transport_triangulation_moved flow_triangulation_moved eroded_count_step relax_cycles relax_rattler_rests
       triaxial_axis triaxial_inertial_number_target triaxial_inertial_number_max triaxial_peak_stress_ratio
       triaxial_peak_axial_strain triaxial_large_strain_stress_ratio triaxial_critical_porosity
       triaxial_initial_porosity triaxial_max_lateral_error triaxial_mean_lateral_error triaxial_median_unbalanced
       triaxial_cycles""".split()},
    "stress": "Pa", "pressure_goal": "Pa", "triaxial_confining_pressure": "Pa", "pore_pressure": "Pa",
    "fines_mass_initial": "kg", "detached_mass": "kg", "detached_fine_mass": "kg", "eroded_mass": "kg",
    "eroded_mass_step": "kg", "eroded_active_mass": "kg", "eroded_active_mass_step": "kg",
    "d50_initial": "m", "triaxial_d50": "m", "csd": "m", "dc_controlling": "m", "throat_length": "m",
    "throat_constriction_radius": "m",
    "permeability": "m2", "kozeny_carman_permeability": "m2", "throat_fluid_area": "m2",
    "erosion_reference_volume": "m3", "pore_void_volume": "m3",
    "conductance_min": "m4 Pa-1 s-1", "conductance_max": "m4 Pa-1 s-1", "throat_conductance": "m4 Pa-1 s-1",
    "flow_seconds": "s", "detach_flow_seconds": "s",
    "fluid_force_total_x": "N", "fluid_force_total_y": "N", "fluid_force_total_z": "N",
    "detach_drift_velocity": "m s-1", "relax_removed_drift_velocity": "m s-1",
    "triaxial_axial_strain_rate": "s-1",
    "triaxial_peak_friction_angle": DEG, "triaxial_large_strain_friction_angle": DEG,
}
PARTICLE_UNITS = {"position": "m", "velocity": "m s-1", "angular_velocity": "rad s-1", "radius": "m", "mass": "kg",
                  "fluid_force": "N", "box/edges": "m", "id": None, "fine": None, "detached": None, "active": None,
                  "contact_count": None}
# SI symbols (base and derived units, with prefixes) that the units module's "SI" system allows
SI = {"m", "kg", "s", "A", "K", "mol", "cd", "rad", "sr", "Hz", "N", "Pa", "J", "W", "C", "V", "F", "S", "Wb", "T",
      "H", "lm", "lx", "Bq", "Gy", "Sv", "kat", "g"}
PREFIX = "YZEPTGMkhdcmunpfazy"

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def fixed_ascii_scalar(obj, name):
    """The value of a scalar fixed-length ASCII string attribute, or None (and a failure)."""
    aid = obj.attrs.get_id(name)
    t = aid.get_type()
    ok = aid.shape == () and isinstance(t, h5py.h5t.TypeStringID) and not t.is_variable_str() \
        and t.get_cset() == h5py.h5t.CSET_ASCII
    check(ok, "%s@%s: not a scalar fixed-length ASCII string" % (obj.name, name))
    v = obj.attrs[name]
    return v.decode() if isinstance(v, bytes) else str(v)


def unit_ok(u):
    factors = u.split(" ")
    seen = set()
    for k, f in enumerate(factors):
        if re.fullmatch(r"[0-9]+(\.[0-9]+)?", f):
            if k != 0:
                return False  # a number must come first
            continue
        m = re.fullmatch(r"([A-Za-z]+)(-?[1-9][0-9]*)?", f)
        if not m:
            return False
        sym = m.group(1)
        if not (sym in SI or (len(sym) > 1 and sym[0] in PREFIX and sym[1:] in SI)) or sym in seen:
            return False
        seen.add(sym)
    return True


def check_unit(ds, expected, where):
    has = "unit" in ds.attrs
    if expected is None:
        check(not has, "%s: dimensionless, yet unit %r" % (where, ds.attrs.get("unit")))
        return
    check(has, "%s: no unit (expected %r)" % (where, expected))
    if has:
        u = fixed_ascii_scalar(ds, "unit")
        check(unit_ok(u), "%s: unit %r is not an H5MD SI unit string" % (where, u))
        check(u == expected, "%s: unit %r, expected %r" % (where, u, expected))


def element(h, path):
    """An H5MD element: a time-dependent group (value, step, optional time) or a dataset."""
    e = h[path]
    if isinstance(e, h5py.Dataset):
        return e
    check("value" in e and "step" in e, "%s: a time-dependent element needs value and step" % path)
    if "value" not in e or "step" not in e:
        return None
    step, value = e["step"], e["value"]
    check(step.ndim == 1 and step.dtype.kind == "i", "%s/step: not a 1-D integer dataset" % path)
    check(value.ndim >= 1 and value.shape[0] == step.shape[0],
          "%s/value: first extent of %s does not match step %s" % (path, value.shape, step.shape))
    check(np.all(np.diff(step[()]) > 0) if step.shape[0] > 1 else True, "%s/step: not increasing" % path)
    if "time" in e:
        t = e["time"]
        check(t.ndim == 1 and t.dtype.kind == "f" and t.shape == step.shape, "%s/time: not Float[%d]" % (path, step.shape[0]))
        check_unit(t, "s", path + "/time")
    return value


for path in sys.argv[1:]:
    with h5py.File(path, "r") as h:
        g = h["h5md"]
        v = g.attrs.get("version")
        check(v is not None and np.asarray(v).dtype.kind == "i" and list(v) == [1, 1], "%s: /h5md@version %r" % (path, v))
        for sub, attrs in (("author", ["name"]), ("creator", ["name", "version"])):
            check(sub in g, "%s: no /h5md/%s" % (path, sub))
            for a in attrs:
                check(sub in g and a in g[sub].attrs, "%s: no /h5md/%s@%s" % (path, sub, a))
        units = g.get("modules/units")
        check(units is not None, "%s: no units module /h5md/modules/units" % path)
        if units is not None:
            check(list(units.attrs.get("version", [])) == [1, 0], "%s: units module version %r" % (path, units.attrs.get("version")))
            check(fixed_ascii_scalar(units, "system") == "SI", "%s: units system is not SI" % path)
        for name, grp in h["particles"].items():
            box = grp["box"]
            check(box.attrs.get("dimension") == 3, "%s: %s/box@dimension" % (path, name))
            b = [x.decode() if isinstance(x, bytes) else x for x in box.attrs.get("boundary", [])]
            check(len(b) == 3 and all(x in ("periodic", "none") for x in b), "%s: %s/box@boundary %r" % (path, name, b))
            for key, unit in PARTICLE_UNITS.items():
                if key not in grp:
                    continue
                ds = element(h, grp.name + "/" + key)
                if ds is not None:
                    check_unit(ds, unit, "%s: %s/%s" % (path, name, key))
            n = grp["id"].shape[0]
            pos = element(h, grp.name + "/position")
            check(pos is not None and pos.shape[1:] == (n, 3), "%s: position of shape %s for %d ids" % (path, pos.shape, n))
        for name in h["observables"]:
            where = "%s: /observables/%s" % (path, name)
            check(name in EXPECTED, "%s: an observable this check does not know; classify it" % where)
            ds = element(h, "/observables/" + name)
            if ds is not None and name in EXPECTED:
                check_unit(ds, EXPECTED[name], where)

if failures:
    print("\n".join("FAIL: " + f for f in failures[:40]))
    print("%d failures" % len(failures))
    sys.exit(1)
print("h5md: %d files conform" % (len(sys.argv) - 1))
