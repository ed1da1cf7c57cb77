"""The soft tips' contact patch on a round rod: no squeeze-out while the rod lies on the patch.

Bullet sees each fingertip as a rigid sphere of radius R touching the capsule at one point, with
the normal along the line of centres. A rod whose axis is offset sideways by δ from the tips'
axis is then pushed further out by N·δ/(R + r) per tip, and while it slips along its axis
Coulomb friction resists that only with the slip's sideways share: the offset e-folds every
≈ μ_g·(R + r)/2 of slide (6–8 mm measured for wood) and a sliding round rod squeezes out of the
grasp (config.RodConfig, test_sliding.py).

The Optoforce dome is soft: pressed by N it sinks Δx = √(N/k) and touches the rod over a patch
of radius a = √(R·Δx), the Hertzian patch the torsion law already uses (config.py). Model
(an assumption, not a consequence of Hertz theory, for which the resultant of a solid sphere's
pressure passes through its centre): the patch is flat, so its pressure pushes along the dome's
axis, the finger's closing direction, wherever the rod's axis lies over the patch (δ ≤ a), and
the dome's curvature acts only beyond it. The sideways force per tip becomes
N·max(0, δ − a)/(R + r): neutral on the patch, like a sphere tip on the square rod's flat face,
and the old squeeze-out once the rod has left it.

Realised as a correction force on the rod at the tip's contact point (and its reaction on the
finger, so the pair is internal to the grasp and the wrist does not feel it): it cancels the
component of Bullet's normal force across the dome's axis and adds the beyond-patch part. Bullet's
normal is the reported one (possibly frozen by the friction anchor, gripper.py), so exactly what
the solver applied is cancelled; the correction is computed after a step and applied in the next
one (1 ms late; the squeeze-out grows over ≈ 150 ms at the S speeds). It acts only across the
dome's axis and through the contact point, so the grip, the friction and the torsion about the
grasp axis are Bullet's as before: at δ = 0 it is zero. Round rods only: on the square rod's flat
faces the patch lies on the face, and Bullet's face normal is already the patch's.
"""
import math

from .floats import mat as _mat


def patch_force_on_rod(normal_n: float, normal_vec, offset, axis, rod_axis,
                       tip_radius_m: float, rod_radius_m: float, k_quadratic: float):
    """Return the correction force on the rod (world, 3 floats) for one tip, or None.

    ``normal_n``: the tip's normal force; ``normal_vec``: Σ n·(contact normal on the rod,
    pointing to the tip) over its contact points, i.e. Bullet's normal force on the tip;
    ``offset``: tip centre minus the nearest point of the rod's axis; ``axis``: the grasp axis
    (unit, world; the dome's axis is ± it); ``rod_axis``: the rod's (unit, world).
    """
    if normal_n <= 0.0 or offset is None:
        return None
    # the squeeze-out direction s = grasp axis × rod axis: the one across the dome's axis in
    # which the rod is curved. Along the rod's axis it is straight, and whatever component
    # Bullet's normal has there (a frozen normal) is left as it is.
    z, u = axis, rod_axis
    sx, sy, sz = z[1] * u[2] - z[2] * u[1], z[2] * u[0] - z[0] * u[2], z[0] * u[1] - z[1] * u[0]
    sn = math.sqrt(sx * sx + sy * sy + sz * sz)
    if sn < 1e-6:  # rod along the grasp axis: no pinch to speak of
        return None
    sx, sy, sz = sx / sn, sy / sn, sz / sn
    # Bullet's normal force on the rod is −normal_vec: cancel its part along s ...
    f = normal_vec[0] * sx + normal_vec[1] * sy + normal_vec[2] * sz
    # ... and put back the dome's curvature beyond the patch: a sphere of radius R at offset
    # δ − a pushes the rod away from the tip's centre
    delta = offset[0] * sx + offset[1] * sy + offset[2] * sz  # signed, towards the tip centre
    a = math.sqrt(tip_radius_m * math.sqrt(normal_n / k_quadratic))
    if abs(delta) > a:
        f -= normal_n * math.copysign(abs(delta) - a, delta) / (tip_radius_m + rod_radius_m)
    return (f * sx, f * sy, f * sz)


def patch_corrections(normals, nvecs, offsets, tip_points, tip_forces, grasp_axis, rod_q, tc,
                      rod_radius_m: float):
    """Return both tips' corrections of a step: [(point, force on the rod) or (None, None)].

    From the tips' contact sums (contacts.py); ``grasp_axis`` (world), ``rod_q`` the rod's
    quaternion, ``tc`` the ``FingertipConfig``. The patch's reaction is on the tip too (the
    Optoforce feels it): it is taken off ``tip_forces`` in place.
    """
    Rr = _mat(rod_q)
    ur = (Rr[0][2], Rr[1][2], Rr[2][2])
    out = []
    for i in range(2):
        f = patch_force_on_rod(normals[i], nvecs[i], offsets[i], grasp_axis, ur, tc.radius_m,
                               rod_radius_m, tc.k_quadratic_n_m2)
        if f is not None and tip_points[i] is not None:
            out.append((tuple(float(v) for v in tip_points[i]), f))
            tf = tip_forces[i]
            tf[0], tf[1], tf[2] = tf[0] - f[0], tf[1] - f[1], tf[2] - f[2]
        else:
            out.append((None, None))
    return out
