"""The contact sums of a step, in plain floats (the 1 kHz path; world.py calls them).

``tip_contacts``: per fingertip, from one getContactPoints of the hand against the rod;
``table_contacts``: the table's forces on a body at their points.
"""
import numpy as np
import pybullet as p

from .floats import mat as _mat


def tip_contacts(cps, rod_state, link_states, tip_frame_indices, tip_of_link: dict, rod_model,
                 cos_normal_tol: float):
    """Return the tips' contact sums from ``cps``, the step's robot–rod contact points.

    Per tip: normal force sum, force on the tip (world), force-weighted point, max depth; also
    flags a tip whose (frozen) contact normal is off the actual sphere–rod normal
    (gripper.py, second trap). Then, for the patch model (tip_patch.py), per tip: the normal
    force alone as a vector on the tip (Bullet's normals, frozen or not), and the tip centre's
    offset from the nearest point of the rod's core (world; None without contacts).
    """
    normals, depths = [0.0, 0.0], [0.0, 0.0]
    forces = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    nvecs = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    offsets = [None, None]
    psum = [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
    stale = [False, False]
    if cps:
        rod_pos, rod_q = rod_state
        R = _mat(rod_q)
        ls = link_states
        geo = []
        # actual normal: tip centre minus the nearest point of the rod's core
        for k in tip_frame_indices:
            cen = ls[k][4]
            e = rod_model.core_offset(
                (cen[0] - rod_pos[0], cen[1] - rod_pos[1], cen[2] - rod_pos[2]), R)
            en = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) ** 0.5 or 1.0
            geo.append((e[0] / en, e[1] / en, e[2] / en))
            offsets[len(geo) - 1] = e
        cos_tol = cos_normal_tol
        for cp in cps:
            i = tip_of_link.get(cp[3])
            if i is None:
                continue
            n = cp[9]
            nb, d1, f1, d2, f2 = cp[7], cp[11], cp[10], cp[13], cp[12]
            # force on body A (the tip): normal along contactNormalOnB (B→A); the reported
            # lateral friction impulses act on A *against* lateralFrictionDir1/2 (checked: a
            # pushed box on a table)
            F = forces[i]
            F[0] += n * nb[0] - f1 * d1[0] - f2 * d2[0]
            F[1] += n * nb[1] - f1 * d1[1] - f2 * d2[1]
            F[2] += n * nb[2] - f1 * d1[2] - f2 * d2[2]
            V = nvecs[i]
            V[0] += n * nb[0]
            V[1] += n * nb[1]
            V[2] += n * nb[2]
            pa, P = cp[5], psum[i]
            P[0] += n * pa[0]
            P[1] += n * pa[1]
            P[2] += n * pa[2]
            normals[i] += n
            if -cp[8] > depths[i]:
                depths[i] = -cp[8]
            gn = geo[i]
            if nb[0] * gn[0] + nb[1] * gn[1] + nb[2] * gn[2] < cos_tol:
                stale[i] = True
    points = [None, None]
    for i in range(2):
        if normals[i] > 0:
            points[i] = np.array(psum[i]) / normals[i]
    return normals, forces, points, depths, stale, nvecs, offsets


def table_contacts(c: int, body: int, table: int, link: int = -2):
    """Return [(point on the table, force on ``body`` (world), link)] of the table contacts."""
    out = []
    kw = {} if link == -2 else {"linkIndexA": link}
    for cp in p.getContactPoints(body, table, physicsClientId=c, **kw):
        n, nb, d1, f1, d2, f2 = cp[9], cp[7], cp[11], cp[10], cp[13], cp[12]
        f = (n * nb[0] - f1 * d1[0] - f2 * d2[0], n * nb[1] - f1 * d1[1] - f2 * d2[1],
             n * nb[2] - f1 * d1[2] - f2 * d2[2])
        out.append((cp[6], f, cp[3]))  # point on the table, force on `body`, link
    return out
