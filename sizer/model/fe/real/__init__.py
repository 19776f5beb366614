"""The rotor in real coordinates: four DOF per node, anisotropic and cross-coupled supports.

The complex coordinates of :mod:`.elements` (r = x + i y, phi = dr/dz) hold only while the
supports are isotropic: a bearing with kxx != kyy or a cross-coupling kxy couples r to its
conjugate, and forward and backward whirl then mix in every response. Here every node keeps its
four real DOFs (x, y, theta_x, theta_y), theta_x and theta_y the rotations about the x and y
axes (right hand, z along the rotor towards the fan), so that dx/dz = theta_y and
dy/dz = -theta_x. The equation of motion is

    M u'' + (C + Omega G) u' + K u = F(t)

with the shaft and disks built from the same element matrices as the complex form (this module
assembles them with :func:`.rotor.assemble` and splits each into its two planes): the x-z plane
sees (x, theta_y), the y-z plane (y, -theta_x), each with the element's K and M, and the
complex form's -i Omega P becomes the skew-symmetric Omega G with G = Tx^T P Ty - Ty^T P Tx.
On isotropic supports the two forms are one equation (tested to 1e-10).

Supports, housings, engine mounts and the pylon are :class:`Connection` s: a 2 x 2 stiffness
[kxx kxy; kyx kyy] and damping between two points (a rotor node, a casing station, a point mass,
or the ground). The force of a connection on its first point is -(K_c + i Omega C_c) (u_a - u_b)
for a relative displacement u_a - u_b, so its K_c enters the global matrix as D^T K_c D with D
the 2 x N operator of that relative displacement (right for an unsymmetric K_c as well).

Analyses (numpy and SciPy; this module is not used inside the NLP):

* :func:`complex_modes`: the quadratic eigenproblem (s^2 M + s (C + Omega G) + K) psi = 0 by the
  state-space form (generalised when some DOFs have no mass, such as a massless casing: they give
  infinite roots, dropped), each root refined by Newton's method on the quadratic problem. A mode's whirl comes
  from its orbits: every node pair (x, y) [or (theta_y, -theta_x)] is split into a forward and a
  backward circle, r = a_f e^{i w t} + a_b e^{-i w t}; the mode is forward when the forward
  circles carry more of its kinetic energy.
* :func:`unbalance_response`: the synchronous response, each node's orbit an :class:`Ellipse`
  (major and minor semi-axes, whirl), each connection's force an ellipse whose major semi-axis is
  the largest force over a revolution.

See docs/structure_model.md.
"""

from .modes import ComplexMode, campbell, complex_modes, describe_mode, refine_mode
from .response import RealResponse, unbalance_force_vector, unbalance_response
from .system import (
    NODE_DOFS,
    PLANAR_TOLERANCE,
    STRUCTURAL_FRACTION,
    Coefficients,
    Connection,
    Ellipse,
    RealSystem,
    add_connection,
    bearing_coefficients,
    forward_backward_energy,
    free_rotor_matrices,
    grounded_system,
    node_orbits,
    node_point,
    plane_maps,
)

__all__ = [
    'Coefficients', 'ComplexMode', 'Connection', 'Ellipse', 'NODE_DOFS', 'PLANAR_TOLERANCE', 'RealResponse',
    'RealSystem', 'STRUCTURAL_FRACTION', 'add_connection', 'bearing_coefficients', 'campbell',
    'complex_modes', 'describe_mode', 'forward_backward_energy', 'free_rotor_matrices', 'grounded_system',
    'node_orbits', 'node_point', 'plane_maps', 'refine_mode', 'unbalance_force_vector', 'unbalance_response',
]
